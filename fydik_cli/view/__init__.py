"""`fydik view`: a result, a running simulation or a collected sweep in the browser.

source.py says where frames come from (a file, followed while a run writes it), scene.py
what the page is told, server.py serves it (starlette on uvicorn), standalone.py writes
one self-contained HTML file, static/ is the page (its own viewer.js, and uPlot for the
charts). docs/viewer.md describes what the page shows.
"""
