# A single Redis for the shared state (maps and intents); use a managed one in production and
# point the skyroute-state Secret at it instead. It persists as compose's does: every write goes
# to the append-only file in /data, a PersistentVolumeClaim, so a restarted pod keeps the maps
# and the accepted intents (the cluster's default StorageClass provisions the volume).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: skyroute-redis-data
  labels:
    app.kubernetes.io/name: skyroute-redis
spec:
  accessModes: ["ReadWriteOnce"]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: skyroute-redis
  labels:
    app.kubernetes.io/name: skyroute-redis
spec:
  replicas: 1
  strategy:
    type: Recreate  # the volume mounts on one node at a time: the old pod goes first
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
          args: ["--save", "", "--appendonly", "yes", "--dir", "/data"]
          ports:
            - name: redis
              containerPort: 6379
          volumeMounts:
            - name: data
              mountPath: /data
          readinessProbe:
            exec:
              command: ["redis-cli", "ping"]
            periodSeconds: 5
          resources:
            requests:
              cpu: 100m
              memory: 128Mi
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: skyroute-redis-data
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
