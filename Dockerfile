# One image for the API and the workers (the compose file picks the command and the health check).
# Pinned base; dependencies in their own layer (a source change does not reinstall them); a non-root user.
FROM python:3.11.7-slim-bookworm

WORKDIR /app
COPY pyproject.toml README.md ./
RUN python -c "import tomllib; print('\n'.join(tomllib.load(open('pyproject.toml', 'rb'))['project']['dependencies']))" \
        > /tmp/requirements.txt \
    && pip install --no-cache-dir -r /tmp/requirements.txt \
    && rm /tmp/requirements.txt

COPY ga ga
COPY slam_runner slam_runner
COPY api api
COPY worker worker
COPY mogaslam mogaslam
RUN pip install --no-cache-dir --no-deps . \
    && useradd --create-home --uid 10001 mogaslam
USER mogaslam
WORKDIR /home/mogaslam
ENV NUMBA_CACHE_DIR=/home/mogaslam/.numba-cache
# the simulator's kernels compiled once, as the user that runs them (numba caches them beside the package)
RUN python -c "from slam_runner.sensors.kernels import warm_up; warm_up()"

ENV PYTHONUNBUFFERED=1
EXPOSE 8000
HEALTHCHECK --interval=10s --timeout=5s --start-period=30s --retries=3 \
    CMD python -c "import sys, httpx; sys.exit(httpx.get('http://127.0.0.1:8000/healthz', timeout=4).status_code != 200)"
CMD ["uvicorn", "--factory", "api.app:main", "--http", "api.http_protocol:ProblemH11Protocol", "--host", "0.0.0.0", "--port", "8000"]
