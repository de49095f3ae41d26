# mesoshock-server on Kubernetes: one pod (SQLite has a single writer), its state on a
# PersistentVolumeClaim, a ClusterIP Service, and a NetworkPolicy. Before applying, create the
# token the server demands of every API call (docs/deploy.md):
#   kubectl create secret generic mesoshock-token --from-literal=token="$(openssl rand -hex 32)"
#   kubectl apply -f deploy/k8s/mesoshock.yaml
# The image is the one of deploy/Dockerfile; push it where the cluster pulls from and set
# image: below.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: mesoshock-data
  labels:
    app.kubernetes.io/name: mesoshock
    app.kubernetes.io/component: server
spec:
  accessModes: ["ReadWriteOnce"]
  resources:
    requests:
      storage: 20Gi
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: mesoshock-server
  labels:
    app.kubernetes.io/name: mesoshock
    app.kubernetes.io/component: server
spec:
  # One writer of the SQLite database, and a ReadWriteOnce volume: never two pods, not even
  # for a moment during a rollout, hence Recreate (the old pod stops before the new starts).
  replicas: 1
  strategy:
    type: Recreate
  selector:
    matchLabels:
      app.kubernetes.io/name: mesoshock
      app.kubernetes.io/component: server
  template:
    metadata:
      labels:
        app.kubernetes.io/name: mesoshock
        app.kubernetes.io/component: server
    spec:
      automountServiceAccountToken: false
      enableServiceLinks: false
      # SIGTERM requeues the running jobs and the server exits within seconds; the margin is
      # for a loaded node. After it the kubelet kills, which loses no job either.
      terminationGracePeriodSeconds: 90
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        fsGroupChangePolicy: OnRootMismatch
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: server
          image: mesoshock:0.1.0
          imagePullPolicy: IfNotPresent
          args: ["--config", "/etc/mesoshock/server.conf"]
          env:
            - name: MESOSHOCK_LISTEN
              value: "0.0.0.0:50051"
            - name: MESOSHOCK_DATA_DIR
              value: /var/lib/mesoshock
            # As many workers as CPUs in the limit: left at 0, the server would count the
            # node's CPUs and oversubscribe the pod's share.
            - name: MESOSHOCK_WORKERS
              value: "2"
            - name: MESOSHOCK_TOKEN_FILE
              value: /run/secrets/mesoshock/token
            # Kubernetes' gRPC probes speak plaintext only, so the server serves plaintext on
            # the pod network (the token is still required; the NetworkPolicy below limits who
            # can connect). Terminate TLS in front of the Service for traffic from outside.
            - name: MESOSHOCK_INSECURE_ALLOW_REMOTE
              value: "true"
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
          # grpc.health.v1 (the server's standard health service, which needs no token): it
          # turns NOT_SERVING as soon as a shutdown begins.
          startupProbe:
            grpc:
              port: 50051
            periodSeconds: 2
            failureThreshold: 60  # up to 2 min for database migrations at start
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 10
            timeoutSeconds: 5
          livenessProbe:
            grpc:
              port: 50051
            periodSeconds: 20
            timeoutSeconds: 5
            failureThreshold: 3
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
            limits:
              cpu: "2"
              memory: 4Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: data
              mountPath: /var/lib/mesoshock
            - name: tmp
              mountPath: /tmp
            - name: token
              mountPath: /run/secrets/mesoshock
              readOnly: true
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: mesoshock-data
        - name: tmp
          emptyDir:
            sizeLimit: 1Gi
        - name: token
          secret:
            secretName: mesoshock-token
            defaultMode: 0440
---
apiVersion: v1
kind: Service
metadata:
  name: mesoshock
  labels:
    app.kubernetes.io/name: mesoshock
    app.kubernetes.io/component: server
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: mesoshock
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: kubernetes.io/h2c
---
# Only pods labelled mesoshock-client=true (in this namespace) may connect.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: mesoshock-server
  labels:
    app.kubernetes.io/name: mesoshock
    app.kubernetes.io/component: server
spec:
  podSelector:
    matchLabels:
      app.kubernetes.io/name: mesoshock
      app.kubernetes.io/component: server
  policyTypes: ["Ingress"]
  ingress:
    - from:
        - podSelector:
            matchLabels:
              mesoshock-client: "true"
      ports:
        - port: 50051
          protocol: TCP
