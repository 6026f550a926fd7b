# One address for all the replicas; no session affinity is needed (docs/cluster.md).
apiVersion: v1
kind: Service
metadata:
  name: specula
  namespace: specula
  labels:
    app.kubernetes.io/name: specula
spec:
  selector:
    app.kubernetes.io/name: specula
  ports:
    - name: http
      port: 80
      targetPort: http
      protocol: TCP
