# Voluntary disruptions (node drains, upgrades) keep at least one replica serving.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: csc3d
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/component: planner
