apiVersion: v1
kind: Service
metadata:
  name: skyroute
  labels:
    app.kubernetes.io/name: skyroute
spec:
  selector:
    app.kubernetes.io/name: skyroute
  ports:
    - name: http
      port: 80
      targetPort: http
