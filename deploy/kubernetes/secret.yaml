# The cluster's secrets: the PostgreSQL URL (user and password included) and the API token. Fill
# them in, or better create the Secret from files so that they never sit in the repository:
#   kubectl -n specula create secret generic specula \
#     --from-literal=cluster-url='postgresql://specula:PASSWORD@postgres.example:5432/specula' \
#     --from-literal=api-token="$(openssl rand -hex 32)"
apiVersion: v1
kind: Secret
metadata:
  name: specula
  namespace: specula
  labels:
    app.kubernetes.io/name: specula
type: Opaque
stringData:
  cluster-url: "postgresql://specula:CHANGE-ME@postgres.example:5432/specula"
  api-token: "CHANGE-ME"
