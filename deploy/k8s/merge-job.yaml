# Joins the shards' COCO files of the data set that deploy/k8s/generate-job.yaml generated
# (apply it once that Job is complete; see there).
apiVersion: batch/v1
kind: Job
metadata:
  name: foldbench-merge
spec:
  completions: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: foldbench:latest
          command: ["/bin/sh", "-c"]
          args:
            - foldbench merge /data/paper
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: foldbench-data
