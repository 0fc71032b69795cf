# The Redis URL of the shared state store. Replace the value (or create the Secret yourself:
# kubectl create secret generic skyroute-state --from-literal=redis-url=redis://...).
apiVersion: v1
kind: Secret
metadata:
  name: skyroute-state
  labels:
    app.kubernetes.io/name: skyroute
type: Opaque
stringData:
  redis-url: redis://skyroute-redis:6379/0
