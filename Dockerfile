# One image for the API and the workers (the compose file picks the command).
FROM python:3.11-slim
WORKDIR /app
COPY pyproject.toml README.md ./
COPY ga ga
COPY slam_runner slam_runner
COPY api api
COPY worker worker
COPY mogaslam mogaslam
COPY examples examples
RUN pip install --no-cache-dir -e . \
    && python -c "from slam_runner.kernels import warm_up; warm_up()"
ENV PYTHONUNBUFFERED=1
EXPOSE 8000
CMD ["uvicorn", "--factory", "api.app:main", "--host", "0.0.0.0", "--port", "8000"]
