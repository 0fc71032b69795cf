# A single Redis for the shared state (maps and intents); use a managed one in production and
# point the skyroute-state Secret at it instead.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: skyroute-redis
  labels:
    app.kubernetes.io/name: skyroute-redis
spec:
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: skyroute-redis
  template:
    metadata:
      labels:
        app.kubernetes.io/name: skyroute-redis
    spec:
      containers:
        - name: redis
          image: redis:7-alpine
          args: ["--save", "", "--appendonly", "yes"]
          ports:
            - name: redis
              containerPort: 6379
          readinessProbe:
            exec:
              command: ["redis-cli", "ping"]
            periodSeconds: 5
          resources:
            requests:
              cpu: 100m
              memory: 128Mi
---
apiVersion: v1
kind: Service
metadata:
  name: skyroute-redis
  labels:
    app.kubernetes.io/name: skyroute-redis
spec:
  selector:
    app.kubernetes.io/name: skyroute-redis
  ports:
    - name: redis
      port: 6379
      targetPort: redis
