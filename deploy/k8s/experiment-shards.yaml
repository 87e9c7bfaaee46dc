# `swpc experiment` as a Kubernetes Indexed Job: pod K of N runs `--shard K/N` and writes
# /runs/shard-K-of-N on the shared volume `swpc-runs` (pvc.yaml). Every pod generates the
# synthetic dataset into its own emptyDir (deterministic, seconds), so pods never write the same
# folder. When the Job is complete, merge-job.yaml merges the shards into /runs/merged.
#
#   kubectl apply -f deploy/k8s/pvc.yaml -f deploy/k8s/experiment-shards.yaml
#   kubectl wait --for=condition=complete --timeout=2h job/swpc-shards
#   kubectl apply -f deploy/k8s/merge-job.yaml
#
# N is `completions` here and the argument of the merge job; change both together. The image
# holds the swpc binary and its bundled models (deploy/Dockerfile).
apiVersion: batch/v1
kind: Job
metadata:
  name: swpc-shards
spec:
  completionMode: Indexed
  completions: 3
  parallelism: 3
  # A failed shard is retried on its own (Kubernetes 1.29+), resuming its partial folder.
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: swpc:latest
          imagePullPolicy: IfNotPresent
          env:
            - name: SHARDS
              value: "3"
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec swpc experiment --quick
              --shard "$JOB_COMPLETION_INDEX/$SHARDS"
              --data /scratch/data
              --out "/runs/shard-$JOB_COMPLETION_INDEX-of-$SHARDS" --resume
          resources:
            requests:
              cpu: "1"
              memory: 2Gi
          volumeMounts:
            - name: runs
              mountPath: /runs
            - name: scratch
              mountPath: /scratch
      volumes:
        - name: runs
          persistentVolumeClaim:
            claimName: swpc-runs
        - name: scratch
          emptyDir: {}
