# Voluntary disruptions (node drains, upgrades) take one replica at a time: its pieces go back to
# the others, and the cluster keeps rendering.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: specula
  namespace: specula
spec:
  maxUnavailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: specula
