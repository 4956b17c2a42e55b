# mogaslam on Docker: Valkey (AOF on a volume), the API, and workers you can scale:
#   VALKEY_PASSWORD=... VALKEY_WORKER_PASSWORD=... MOGASLAM_API_TOKEN=... docker compose up -d --scale worker=4
# Nothing is open by default: compose refuses to start until the three secrets are set (long random strings,
# e.g. `python -c "import secrets; print(secrets.token_urlsafe(32))"`). The API and its controller use the
# default Valkey user (VALKEY_PASSWORD); workers use the `worker` user, the stack's worker ACL exactly
# (mogaslam.credentials.worker_acl; tests/test_compose.py holds them equal): rq's keys and its own, no script, no
# study. Remote workers: REDIS_URL=redis://worker:PASSWORD@HOST:6379/0
# (see README, "More machines").
services:
  valkey:
    image: valkey/valkey:9
    command: ["valkey-server", "--appendonly", "yes", "--appendfsync", "everysec",
              "--maxmemory-policy", "noeviction",
              "--requirepass", "${VALKEY_PASSWORD:?set VALKEY_PASSWORD}",
              "--user", "worker", "on", ">${VALKEY_WORKER_PASSWORD:?set VALKEY_WORKER_PASSWORD}",
              "resetkeys", "~rq:queue:*", "~rq:queues", "~rq:job:*", "~rq:results:*", "~rq:execution:*",
              "~rq:executions:*", "~rq:registry:*", "~rq:wip:*", "~rq:finished:*", "~rq:failed:*", "~rq:deferred:*",
              "~rq:ready:*", "~rq:scheduled:*", "~rq:canceled:*", "~rq:clean_registries:*",
              "~rq:clean_started_registry:*", "~rq:clean_groups", "~rq:groups", "~rq:group:*", "~rq:rl-keys",
              "~rq:workers", "~rq:workers:*", "~rq:worker:worker.*", "~mogaslam:w:worker:*", "~mogaslam:wake",
              "%R~rq:worker:*", "%R~rq:suspended", "resetchannels", "&rq:pubsub:worker.*", "-@all", "+ping", "+echo",
              "+info", "+hello", "+client|setname", "+client|getname", "+client|id", "+client|info",
              "+client|setinfo", "+acl|whoami", "+multi", "+exec", "+discard", "+watch", "+unwatch", "+exists",
              "+type", "+del", "+unlink", "+expire", "+pexpire", "+expireat", "+pexpireat", "+persist", "+ttl",
              "+pttl", "+get", "+set", "+setex", "+psetex", "+setnx", "+mget", "+incr", "+incrby", "+hset", "+hsetnx",
              "+hmset", "+hget", "+hmget", "+hgetall", "+hdel", "+hexists", "+hincrby", "+hincrbyfloat", "+hkeys",
              "+hvals", "+hlen", "+lpush", "+rpush", "+lpop", "+rpop", "+blpop", "+lmove", "+blmove", "+lrange",
              "+ltrim", "+lrem", "+llen", "+lpos", "+lindex", "+sadd", "+srem", "+smembers", "+sismember", "+scard",
              "+zadd", "+zrem", "+zrange", "+zrangebyscore", "+zrevrangebyscore", "+zremrangebyscore", "+zscore",
              "+zcard", "+zcount", "+xadd", "+xrange", "+xrevrange", "+xtrim", "+xlen", "+subscribe", "+unsubscribe"]
    volumes:
      - valkey-data:/data
    ports:
      - "127.0.0.1:6379:6379"   # loopback only; open it to your private network to add remote workers
    healthcheck:
      test: ["CMD-SHELL", "valkey-cli --no-auth-warning -a \"$$VALKEY_PASSWORD\" ping | grep -q PONG"]
      interval: 5s
      timeout: 3s
      retries: 10
    environment:
      VALKEY_PASSWORD: ${VALKEY_PASSWORD:?set VALKEY_PASSWORD}
    restart: unless-stopped

  api:
    build: .
    environment:
      REDIS_URL: redis://:${VALKEY_PASSWORD:?set VALKEY_PASSWORD}@valkey:6379/0
      MOGASLAM_API_TOKEN: ${MOGASLAM_API_TOKEN:?set MOGASLAM_API_TOKEN}
    ports:
      - "127.0.0.1:8000:8000"
    depends_on:
      valkey:
        condition: service_healthy
    restart: unless-stopped

  worker:
    build: .
    command: ["mogaslam", "worker"]
    healthcheck:
      disable: true   # the image's check asks the API; a worker's health is its beat (/healthz counts it)
    environment:
      REDIS_URL: redis://worker:${VALKEY_WORKER_PASSWORD:?set VALKEY_WORKER_PASSWORD}@valkey:6379/0
    depends_on:
      valkey:
        condition: service_healthy
    restart: unless-stopped

volumes:
  valkey-data:
