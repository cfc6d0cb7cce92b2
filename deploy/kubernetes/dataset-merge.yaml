# Joins the shards of deploy/kubernetes/dataset.yaml into /data/dataset.bin.
# `cinet dataset --merge` refuses a set with a shard missing, repeated or of
# another build, naming the file.
apiVersion: batch/v1
kind: Job
metadata:
  name: cinet-dataset-merge
spec:
  backoffLimit: 2
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: merge
          image: cinet:latest
          command: ["/bin/sh", "-c"]
          args:
            - cinet dataset --merge /data/shards/shard-*.bin --out /data/dataset.bin
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: cinet-data }
