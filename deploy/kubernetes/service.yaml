apiVersion: v1
kind: Service
metadata:
  name: csc3d
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/component: planner
  ports:
    - name: http
      port: 80
      targetPort: http
      protocol: TCP
