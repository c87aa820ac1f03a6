# RDA classroom image: the Panel app on port 5006.
#   docker build -t rda .
#   docker run --rm -p 5006:5006 -e BOKEH_ALLOW_WS_ORIGIN=localhost:5006 rda
# See rda_app/README-app.md ("Classroom with Docker") for the websocket origin.
FROM python:3.12-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PYTHONPATH=/app \
    RDA_CACHE_DIR=/tmp/rda-kernels \
    NUMBA_CACHE_DIR=/tmp/numba-cache \
    BOKEH_ALLOW_WS_ORIGIN=localhost:5006,127.0.0.1:5006

WORKDIR /app

# Dependencies first (pinned, wheels only), so code changes reuse this layer.
COPY docker/constraints.txt /app/docker/constraints.txt
RUN pip install --no-cache-dir --only-binary=:all: -r /app/docker/constraints.txt

# The source (imported through PYTHONPATH; nothing is built).
COPY rda_core /app/rda_core
COPY rda_app /app/rda_app
COPY static /app/static

RUN useradd --uid 10001 --no-create-home --shell /usr/sbin/nologin rda
USER 10001

EXPOSE 5006

HEALTHCHECK --interval=30s --timeout=5s --start-period=30s --retries=3 \
    CMD ["python", "-c", "import sys, urllib.request; sys.exit(0 if urllib.request.urlopen('http://127.0.0.1:5006/liveness', timeout=4).status == 200 else 1)"]

# The websocket origins allowed are BOKEH_ALLOW_WS_ORIGIN (above; it overrides
# the flag below): set it to the address students type, e.g.
# -e BOKEH_ALLOW_WS_ORIGIN=192.168.1.10:5006
CMD ["panel", "serve", "rda_app/app.py", "--static-dirs", "rda-static=static", \
     "--websocket-max-message-size", "2097152", \
     "--address", "0.0.0.0", "--port", "5006", "--liveness", \
     "--allow-websocket-origin", "localhost:5006"]
