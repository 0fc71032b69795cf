# skyroute with shared state, two ways (run from the repository root):
#
#   docker compose -f deploy/compose.yaml up --build
#       two replicas (http://localhost:8001 and :8002) sharing one Redis: a map registered or
#       an intent accepted on either is seen by both.
#   docker compose -f deploy/compose.yaml --profile embedded up --build skyroute
#       one container (http://localhost:8000), two worker processes sharing the embedded
#       SQLite store on a volume; no Redis.
name: skyroute

x-replica: &replica
  build:
    context: ..
  image: skyroute:latest
  environment:
    SKYROUTE_REDIS_URL: redis://redis:6379/0
    WEB_CONCURRENCY: "2"
  depends_on:
    redis:
      condition: service_healthy
  restart: unless-stopped

services:
  redis:
    image: redis:7-alpine
    command: ["redis-server", "--save", "", "--appendonly", "yes"]
    volumes:
      - redis-data:/data
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 5s
      timeout: 3s
      retries: 10

  replica-a:
    <<: *replica
    ports:
      - "8001:8000"

  replica-b:
    <<: *replica
    ports:
      - "8002:8000"

  skyroute:
    profiles: ["embedded"]
    build:
      context: ..
    image: skyroute:latest
    environment:
      SKYROUTE_STATE_DIR: /var/lib/skyroute
      WEB_CONCURRENCY: "2"
    volumes:
      - skyroute-state:/var/lib/skyroute
    ports:
      - "8000:8000"
    restart: unless-stopped

volumes:
  redis-data:
  skyroute-state:
