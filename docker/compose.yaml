# RDA for a classroom with a Dask cluster: the app, a Dask scheduler and two Dask workers, all from
# the same image (the Dockerfile at the top of the repository), each with a read-only root
# filesystem and a tmpfs /tmp for what it writes (caches, Dask's spill directory).
#   docker build -t rda .
#   RDA_ORIGIN=192.168.1.10:5006 docker compose -f docker/compose.yaml up
# The Sweeps page then runs its chunks on the workers (RDA_DASK_SCHEDULER); everything else runs in
# the app's own worker pool. See README.md, section "Classroom with Docker".
name: rda-classroom

x-rda: &rda
  image: rda
  read_only: true
  tmpfs:
    - /tmp
  restart: unless-stopped

x-env: &env
  # one numba thread per process: the Dask workers, not numba's threads, share the CPUs
  NUMBA_NUM_THREADS: "1"

services:
  scheduler:
    <<: *rda
    entrypoint: ["dask", "scheduler", "--host", "0.0.0.0", "--port", "8786", "--no-dashboard"]
    environment:
      <<: *env
    healthcheck:
      test: ["CMD", "python", "-c", "import socket; socket.create_connection(('127.0.0.1', 8786), 4).close()"]
      interval: 10s
      timeout: 5s
      retries: 3

  worker:
    <<: *rda
    # one process with one thread per worker; two workers (replicas)
    entrypoint: ["dask", "worker", "tcp://scheduler:8786", "--nworkers", "1", "--nthreads", "1",
                 "--memory-limit", "2GiB", "--local-directory", "/tmp/dask-worker", "--no-dashboard"]
    environment:
      <<: *env
    deploy:
      replicas: 2
    depends_on:
      scheduler:
        condition: service_healthy
    healthcheck:
      disable: true   # the image's check probes the app's port; a worker's health is the scheduler's business

  app:
    <<: *rda
    build:
      context: ..        # the repository (this file is in docker/)
    ports:
      - "5006:5006"
    environment:
      <<: *env
      RDA_DASK_SCHEDULER: tcp://scheduler:8786
      BOKEH_ALLOW_WS_ORIGIN: ${RDA_ORIGIN:-localhost:5006}
    depends_on:
      scheduler:
        condition: service_healthy
