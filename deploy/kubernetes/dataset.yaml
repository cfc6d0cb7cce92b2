# The increment network's training set on Kubernetes: an Indexed Job builds
# shard I of N (I = the pod's completion index), a second Job merges them.
# Every pod writes to one shared volume (a ReadWriteMany claim, `cinet-data`).
# The shards are the same whatever node builds them, and their merge is the
# one-process build byte for byte (crates/cinet-cli/tests/shards.rs).
#
#     kubectl apply -f deploy/kubernetes/dataset.yaml
#     kubectl wait --for=condition=complete job/cinet-dataset-shards --timeout=24h
#     kubectl apply -f deploy/kubernetes/dataset-merge.yaml
#
# N is `completions` below and in the --shard argument; change both. The flags
# after `dataset` are the build's (here the paper's scale); keep them the same
# in every shard.
apiVersion: batch/v1
kind: Job
metadata:
  name: cinet-dataset-shards
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimit: 32
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: shard
          image: cinet:latest
          command: ["/bin/sh", "-c"]
          # A shard is written to a temporary name and renamed, so a pod that
          # died half-way leaves no file that looks finished.
          args:
            - >-
              cinet dataset --paper --seed 0 --threads 2 --quiet
              --shard "${JOB_COMPLETION_INDEX}/16"
              --out "/data/shards/shard-${JOB_COMPLETION_INDEX}.bin.tmp" &&
              mv "/data/shards/shard-${JOB_COMPLETION_INDEX}.bin.tmp"
              "/data/shards/shard-${JOB_COMPLETION_INDEX}.bin"
          resources:
            requests: { cpu: "2", memory: 2Gi }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: cinet-data }
