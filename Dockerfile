# skyroute: the planning service in a container, for demos and deployment.
#
#   docker build -t skyroute .
#   docker run -p 8000:8000 skyroute
#
# Environment: PORT (default 8000), WEB_CONCURRENCY (uvicorn workers, default 1),
# SKYROUTE_* (the service's settings; SKYROUTE_STATE_DIR, default /var/lib/skyroute, holds the
# embedded state store, SKYROUTE_REDIS_URL replaces it with Redis), NUMBA_CACHE_DIR (compiled
# kernels; must stay writable).

ARG PYTHON_IMAGE=python:3.11-slim-bookworm

# --- builder: install the project and its dependencies into a virtualenv -------------------
FROM ${PYTHON_IMAGE} AS builder

ENV PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PIP_NO_CACHE_DIR=1

RUN python -m venv /opt/venv
ENV PATH=/opt/venv/bin:$PATH

WORKDIR /src
COPY pyproject.toml README.md ./
COPY planner ./planner
COPY service ./service
COPY clients ./clients
RUN pip install --no-cache-dir .

# --- runtime: the virtualenv, a non-root user, warm kernels ---------------------------------
FROM ${PYTHON_IMAGE} AS runtime

LABEL org.opencontainers.image.title="skyroute" \
      org.opencontainers.image.description="Path-planning microservice for UAVs over cities" \
      org.opencontainers.image.licenses="MIT"

ENV PATH=/opt/venv/bin:$PATH \
    PYTHONUNBUFFERED=1 \
    PYTHONDONTWRITEBYTECODE=1 \
    NUMBA_CACHE_DIR=/var/cache/skyroute/numba \
    SKYROUTE_STATE_DIR=/var/lib/skyroute \
    PORT=8000 \
    WEB_CONCURRENCY=1

RUN groupadd --system --gid 10001 skyroute \
    && useradd --system --no-log-init --uid 10001 --gid skyroute \
        --create-home --home-dir /home/skyroute --shell /usr/sbin/nologin skyroute \
    && mkdir -p "$NUMBA_CACHE_DIR" "$SKYROUTE_STATE_DIR" \
    && chown -R skyroute:skyroute /var/cache/skyroute "$SKYROUTE_STATE_DIR"

COPY --from=builder /opt/venv /opt/venv

USER 10001:10001
WORKDIR /home/skyroute

# Compile the numba kernels into the cache now, so that a new container is ready at once; the
# service warms up again at start (a no-op load from the cache on the same kind of CPU, a
# recompile into the writable cache on another).
RUN python -c "import planner; planner.warm_up()"

EXPOSE 8000

HEALTHCHECK --interval=30s --timeout=5s --start-period=60s --retries=3 \
    CMD ["python", "-c", "import os, urllib.request; urllib.request.urlopen('http://127.0.0.1:' + os.environ.get('PORT', '8000') + '/livez', timeout=4)"]

# uvicorn reads WEB_CONCURRENCY itself; the port comes from PORT. exec keeps uvicorn as PID 1 so
# that it receives SIGTERM and shuts down gracefully.
CMD ["sh", "-c", "exec uvicorn service.main:app --host 0.0.0.0 --port \"${PORT}\" --workers \"${WEB_CONCURRENCY}\""]
