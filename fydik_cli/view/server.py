"""The viewer's local web server: starlette routes over a `FrameSource`, served by uvicorn
on 127.0.0.1.

    GET  /                      the page (static/index.html, viewer.js, uPlot)
    GET  /api/meta?case=K       the structure and what the file holds (scene.describe), JSON
    GET  /api/frames?start=A&stop=B&vars=x,y,spring_force&case=K
                                frames A..B-1 as little-endian float32, frame after frame
    GET  /api/scale?var=NAME    the colour scale's top over every frame so far
    GET  /api/history?kind=spring&index=I   one element's time histories, JSON
    GET  /api/energy            the energies and the balance residual, JSON
    GET  /api/sweep             a collected sweep's swept values and metrics, JSON
    WS   /api/live              {"frames", "status", "generation", "path"} whenever they change

Reads run in a worker thread (the source locks around its file), so that a long read does
not hold up the live messages.
"""

from __future__ import annotations

import asyncio
from pathlib import Path

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.websockets import WebSocket, WebSocketDisconnect

from ..plot import PlotError
from . import scene
from .source import SourceError

STATIC = Path(__file__).parent / "static"


def make_app(source) -> Starlette:
    """The ASGI application serving `source` (a FrameSource)."""
    scales = scene.Scales()

    def case_of(request) -> int | None:
        text = request.query_params.get("case")
        return int(text) if text not in (None, "") else None

    async def guarded(work):
        try:
            return await run_in_threadpool(work)
        except SourceError as exc:  # not there yet, or mid-write: the page asks again
            return JSONResponse({"error": str(exc), "retry": True}, status_code=503)
        except (PlotError, ValueError, KeyError) as exc:
            return JSONResponse({"error": str(exc)}, status_code=400)

    async def page(request):
        return FileResponse(STATIC / "index.html")

    async def meta(request):
        def work():
            state = source.refresh()
            light = request.query_params.get("light") == "1"
            return JSONResponse(scene.describe(source.dataset(case_of(request)), state, light))

        return await guarded(work)

    async def frames(request):
        def work():
            state = source.refresh()
            start, stop = int(request.query_params["start"]), int(request.query_params["stop"])
            names = [n for n in request.query_params["vars"].split(",") if n]
            case = case_of(request)
            ds = source.dataset(case)
            known = scene.frame_variables(ds)
            unknown = [n for n in names if n not in known]
            if unknown:
                raise ValueError(f"no frame variable {', '.join(unknown)} (there are {', '.join(known)})")
            stop = min(stop, state.frames)
            if not 0 <= start < stop:
                raise ValueError(f"frames {start}..{stop}: the file has {state.frames}")
            width = sum(ds.sizes[known[n]] for n in names)
            if (stop - start) * width * 4 > scene.FRAME_LIMIT:
                raise ValueError(f"frames {start}..{stop}: more than {scene.FRAME_LIMIT >> 20} MiB at once")
            body = scene.frame_block(ds, names, start, stop, lambda n, a, b: source.read(n, a, b, case))
            return Response(
                body,
                media_type="application/octet-stream",
                headers={"X-Frames": str(stop - start), "X-Generation": str(state.generation)},
            )

        return await guarded(work)

    async def scale(request):
        def work():
            state = source.refresh()
            name = request.query_params["var"]
            ds = source.dataset(case_of(request))
            key = (state.path, state.generation, case_of(request))
            return JSONResponse({"var": name, "top": scales.top(ds, name, state.frames, key), "frames": state.frames})

        return await guarded(work)

    async def history(request):
        def work():
            state = source.refresh()
            ds = source.dataset(case_of(request))
            return JSONResponse(
                scene.element_history(
                    ds, request.query_params["kind"], int(request.query_params["index"]), state.frames
                )
            )

        return await guarded(work)

    async def energy(request):
        def work():
            state = source.refresh()
            return JSONResponse(scene.energies(source.dataset(case_of(request)), state.frames))

        return await guarded(work)

    async def sweep(request):
        def work():
            whole = source.sweep()
            if whole is None:
                return JSONResponse(None)
            case = case_of(request)
            return JSONResponse(scene.sweep_summary(whole, case if case is not None else int(whole["case"].values[0])))

        return await guarded(work)

    async def live(websocket: WebSocket):
        await websocket.accept()
        state = None
        try:
            while True:
                state = (
                    await run_in_threadpool(source.wait, state, 2.0)
                    if state is not None
                    else await run_in_threadpool(source.refresh)
                )
                await websocket.send_json(
                    {"frames": state.frames, "status": state.status, "generation": state.generation, "path": state.path}
                )
                if not getattr(source, "follow", False):
                    await websocket.receive_text()  # a finished file does not change: wait for the page to go
        except (WebSocketDisconnect, asyncio.CancelledError, RuntimeError):
            return

    routes = [
        Route("/", page),
        Route("/favicon.ico", lambda request: Response(status_code=204)),
        Route("/api/meta", meta),
        Route("/api/frames", frames),
        Route("/api/scale", scale),
        Route("/api/history", history),
        Route("/api/energy", energy),
        Route("/api/sweep", sweep),
        WebSocketRoute("/api/live", live),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]
    return Starlette(routes=routes)


def serve(source, sock, on_ready=None):
    """Serve the viewer on the listening socket until Ctrl-C (uvicorn stops gracefully,
    then re-raises the signal: KeyboardInterrupt here). on_ready(): once it accepts."""
    import uvicorn

    config = uvicorn.Config(
        make_app(source), log_level="warning", lifespan="off", ws="websockets-sansio", ws_ping_interval=None
    )
    server = uvicorn.Server(config)
    if on_ready is not None:

        async def started():
            while not server.started:
                await asyncio.sleep(0.02)
            on_ready()

        async def main():
            waiter = asyncio.ensure_future(started())
            await server.serve(sockets=[sock])
            waiter.cancel()

        asyncio.run(main())
    else:
        server.run(sockets=[sock])
