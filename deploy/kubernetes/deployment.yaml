# The render replicas: `specula serve --cluster` from the project's image (docker/Dockerfile),
# every one alike; any of them answers any request, so the Service spreads requests freely.
# Size: replicas x --threads render threads (docs/cluster.md, "Sizing"); the CPU request below is
# one render thread each. Jobs live in PostgreSQL: no volume, and a read-only root file system.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: specula
  namespace: specula
  labels:
    app.kubernetes.io/name: specula
spec:
  replicas: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: specula
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: specula
    spec:
      # SIGTERM: a replica stops claiming, finishes its pieces within SPECULA_GRACE_SECONDS and hands
      # the rest back to the cluster; this period must be longer.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: specula
          image: specula:latest
          imagePullPolicy: IfNotPresent
          ports:
            - name: http
              containerPort: 8080
              protocol: TCP
          env:
            - name: SPECULA_CLUSTER_URL
              valueFrom:
                secretKeyRef:
                  name: specula
                  key: cluster-url
            - name: SPECULA_API_TOKEN
              valueFrom:
                secretKeyRef:
                  name: specula
                  key: api-token
            # A cluster keeps its jobs in the database: no --data-dir (the image sets one).
            - name: SPECULA_DATA_DIR
              value: ""
            - name: SPECULA_THREADS
              value: "1"
            - name: SPECULA_GRACE_SECONDS
              value: "25"
          resources:
            requests:
              cpu: "1"
              memory: 512Mi
            limits:
              memory: 4Gi
          # /livez: the process serves HTTP (a restart helps otherwise). /readyz: it takes jobs and
          # its database answers; a replica that lost the database leaves the Service until it is
          # back, and recovers by itself.
          livenessProbe:
            httpGet:
              path: /livez
              port: http
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 5
            timeoutSeconds: 3
            failureThreshold: 2
          startupProbe:
            httpGet:
              path: /livez
              port: http
            periodSeconds: 2
            failureThreshold: 30
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop:
                - ALL
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir: {}
