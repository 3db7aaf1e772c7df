# Scale on CPU: the solver is CPU-bound and stateless, so CPU is what a replica runs out of first.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: csc3d
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: csc3d
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
