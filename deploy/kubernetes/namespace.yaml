apiVersion: v1
kind: Namespace
metadata:
  name: specula
  labels:
    app.kubernetes.io/name: specula
