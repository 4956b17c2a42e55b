# mogaslam on Docker: Valkey (AOF on a volume), the API, and workers you can scale:
#   docker compose up -d --scale worker=4
# Workers on other machines join by pointing REDIS_URL at this Valkey (see README, "More machines").
services:
  valkey:
    image: valkey/valkey:9
    command: ["valkey-server", "--appendonly", "yes", "--appendfsync", "everysec",
              "--maxmemory-policy", "noeviction", "--requirepass", "${VALKEY_PASSWORD:-change-me}"]
    volumes:
      - valkey-data:/data
    ports:
      - "127.0.0.1:6379:6379"   # loopback only; open it to your private network to add remote workers
    healthcheck:
      test: ["CMD", "valkey-cli", "-a", "${VALKEY_PASSWORD:-change-me}", "ping"]
      interval: 5s
      timeout: 3s
      retries: 10
    restart: unless-stopped

  api:
    build: .
    environment:
      REDIS_URL: redis://:${VALKEY_PASSWORD:-change-me}@valkey:6379/0
    ports:
      - "127.0.0.1:8000:8000"
    depends_on:
      valkey:
        condition: service_healthy
    restart: unless-stopped

  worker:
    build: .
    command: ["mogaslam", "worker"]
    environment:
      REDIS_URL: redis://:${VALKEY_PASSWORD:-change-me}@valkey:6379/0
    depends_on:
      valkey:
        condition: service_healthy
    restart: unless-stopped

volumes:
  valkey-data:
