"""`fydik view`: a result, a running simulation or a collected sweep in the browser.

source.py says where frames come from (a file, followed while a run writes it), scene.py
what the page is told, server.py serves it (starlette on uvicorn), standalone.py writes
one self-contained HTML file, static/ is the page (its own viewer.js, and uPlot for the
charts). docs/viewer.md describes what the page shows.
"""


def listening_socket(port: int = 0, host: str = "127.0.0.1"):
    """A socket listening on host:port (0: a free port chosen by the system). Here, not in
    server.py: `fydik run --view` opens it without importing the server (nor matplotlib)."""
    import socket

    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.bind((host, port))
    sock.listen(64)
    return sock
