# RDA classroom image: the Panel app on port 5006.
#   docker build -t rda .
#   docker run --rm --read-only --tmpfs /tmp -p 5006:5006 -e BOKEH_ALLOW_WS_ORIGIN=localhost:5006 rda
# See README.md, section "Classroom with Docker" (origins, a password, limits, a read-only root);
# with a Dask scheduler and two workers: docker compose -f docker/compose.yaml up.
#
# The base image is a tag, not a digest: a digest can only be read from the registry, which the
# machines this file is written and tested on cannot reach. To pin it, read the digest where the
# image is built (docker buildx imagetools inspect python:3.12-slim-trixie, or docker pull it and
# docker inspect --format '{{index .RepoDigests 0}}' python:3.12-slim-trixie) and build with
#   docker build --build-arg PYTHON_IMAGE=python:3.12-slim-trixie@sha256:<digest> -t rda .
ARG PYTHON_IMAGE=python:3.12-slim-trixie
FROM ${PYTHON_IMAGE}

# Nothing is written outside /tmp (a tmpfs with --read-only --tmpfs /tmp): no bytecode files, and
# the caches of matplotlib, numba and RDA's compiled kernels (rda_core.jit.cache_dir) live there.
ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PYTHONPATH=/app \
    TMPDIR=/tmp \
    MPLCONFIGDIR=/tmp/matplotlib \
    NUMBA_CACHE_DIR=/tmp/numba-cache \
    RDA_CACHE_DIR=/tmp/rda-kernels \
    DASK_CONFIG=/tmp/dask-config \
    DASK_TEMPORARY_DIRECTORY=/tmp/dask \
    BOKEH_ALLOW_WS_ORIGIN=localhost:5006,127.0.0.1:5006

WORKDIR /app

# Dependencies first, so code changes reuse this layer: pyproject.toml's [project] dependencies and
# its "scale" extra (dask.distributed and pyarrow: the same image runs the Dask scheduler and workers
# of docker/compose.yaml), pinned by the lock file CI tests with (docker/constraints.txt), wheels only.
COPY docker/constraints.txt /app/docker/constraints.txt
COPY pyproject.toml /app/pyproject.toml
RUN python -c "import tomllib; p = tomllib.load(open('/app/pyproject.toml', 'rb'))['project']; print('\n'.join(p['dependencies'] + p['optional-dependencies']['scale']))" > /tmp/requirements.txt \
    && pip install --no-cache-dir --only-binary=:all: -c /app/docker/constraints.txt -r /tmp/requirements.txt \
    && rm /tmp/requirements.txt

# The source (imported through PYTHONPATH; nothing is built).
COPY rda_core /app/rda_core
COPY rda_app /app/rda_app
COPY static /app/static

RUN useradd --uid 10001 --no-create-home --shell /usr/sbin/nologin rda
USER 10001

EXPOSE 5006

HEALTHCHECK --interval=30s --timeout=5s --start-period=30s --retries=3 \
    CMD ["python", "-c", "import sys, urllib.request; sys.exit(0 if urllib.request.urlopen('http://127.0.0.1:5006/liveness', timeout=4).status == 200 else 1)"]

# The websocket origins allowed are BOKEH_ALLOW_WS_ORIGIN (above; it overrides the flag below):
# set it to the address students type, e.g. -e BOKEH_ALLOW_WS_ORIGIN=192.168.1.10:5006.
# Sessions: one server process (the job pool is per process), a keep-alive ping every 10 s, a
# closed tab's session (and its jobs) dropped after 30 s without a connection (checked every 5 s),
# 300 s for a loaded page to open its websocket. Jobs: RDA_MAX_WORKERS, RDA_JOB_LIMITS (README).
# A password: append --basic-auth and --cookie-secret (README, "A password on a shared network").
ENTRYPOINT ["panel", "serve", "rda_app/app.py", "--static-dirs", "rda-static=static", \
            "--websocket-max-message-size", "2097152", \
            "--address", "0.0.0.0", "--port", "5006", "--liveness", \
            "--allow-websocket-origin", "localhost:5006", \
            "--num-procs", "1", "--keep-alive", "10000", "--check-unused-sessions", "5000", \
            "--unused-session-lifetime", "30000", "--session-token-expiration", "300"]
CMD []
