# Stateless replicas of csc3d. Shutdown, in order: the pod is removed from the Service's endpoints
# and the preStop pause (5 s) lets every load balancer notice; then SIGTERM: /readyz turns 503,
# accepting stops, in-flight requests get SHUTDOWN_GRACE (10 s), and the process exits 0. The
# termination grace period (30 s) is above pause + grace + the log flush, so Kubernetes never
# has to kill a draining pod.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: csc3d
spec:
  replicas: 2
  revisionHistoryLimit: 5
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 1
      maxUnavailable: 0
  selector:
    matchLabels:
      app.kubernetes.io/component: planner
  template:
    metadata:
      labels:
        app.kubernetes.io/component: planner
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "8080"
        prometheus.io/path: /metrics
    spec:
      terminationGracePeriodSeconds: 30
      automountServiceAccountToken: false
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 65532
        runAsGroup: 65532
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: csc3d
          image: csc3d
          imagePullPolicy: IfNotPresent
          ports:
            - name: http
              containerPort: 8080
              protocol: TCP
          env:
            - name: HOST
              value: "0.0.0.0"
            - name: PORT
              value: "8080"
            - name: LOG_FORMAT
              value: json
            # One compute thread per CPU of the limit below (the default is one per visible core).
            - name: COMPUTE_THREADS
              value: "2"
            - name: SHUTDOWN_GRACE
              value: "10"
            - name: SHUTDOWN_DELAY
              value: "0"
          resources:
            requests:
              cpu: "1"
              memory: 128Mi
            limits:
              cpu: "2"
              memory: 512Mi
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 10
            timeoutSeconds: 2
            failureThreshold: 3
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 2
            timeoutSeconds: 1
            failureThreshold: 1
          startupProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 1
            failureThreshold: 30
          lifecycle:
            # The image has no shell, so the pause is the kubelet's own sleep (Kubernetes >= 1.30).
            preStop:
              sleep:
                seconds: 5
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
