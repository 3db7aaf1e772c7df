# csc3d as a kustomize base: `kubectl apply -k deploy/kubernetes` (or `kubectl kustomize` to see it).
# An overlay sets the image (`images:`), the namespace and the replica bounds for its cluster.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
labels:
  - pairs:
      app.kubernetes.io/name: csc3d
      app.kubernetes.io/part-of: csc3d
    includeSelectors: true
resources:
  - deployment.yaml
  - service.yaml
  - hpa.yaml
  - pdb.yaml
images:
  - name: csc3d
    newTag: 0.1.0
