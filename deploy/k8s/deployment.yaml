apiVersion: apps/v1
kind: Deployment
metadata:
  name: skyroute
  labels:
    app.kubernetes.io/name: skyroute
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: skyroute
  template:
    metadata:
      labels:
        app.kubernetes.io/name: skyroute
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
      terminationGracePeriodSeconds: 30
      containers:
        - name: skyroute
          image: skyroute:latest
          imagePullPolicy: IfNotPresent
          ports:
            - name: http
              containerPort: 8000
          env:
            - name: PORT
              value: "8000"
            - name: WEB_CONCURRENCY
              value: "1"
            - name: SKYROUTE_REDIS_URL
              valueFrom:
                secretKeyRef:
                  name: skyroute-state
                  key: redis-url
          resources:
            requests:
              cpu: "1"
              memory: 768Mi
            limits:
              memory: 1536Mi
          startupProbe:
            httpGet:
              path: /livez
              port: http
            periodSeconds: 2
            failureThreshold: 60
          livenessProbe:
            httpGet:
              path: /livez
              port: http
            periodSeconds: 10
            timeoutSeconds: 5
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 5
            timeoutSeconds: 3
          securityContext:
            allowPrivilegeEscalation: false
            capabilities:
              drop: ["ALL"]
