# Merges the shards written by experiment-shards.yaml into /runs/merged on the `swpc-runs`
# volume. Apply it once `job/swpc-shards` is complete (Kubernetes Jobs have no dependencies):
#
#   kubectl wait --for=condition=complete --timeout=2h job/swpc-shards
#   kubectl apply -f deploy/k8s/merge-job.yaml
#   kubectl logs job/swpc-merge
apiVersion: batch/v1
kind: Job
metadata:
  name: swpc-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: swpc:latest
          imagePullPolicy: IfNotPresent
          env:
            - name: SHARDS
              value: "3"
          command: ["/bin/sh", "-c"]
          args:
            - >-
              set -e;
              dirs="";
              k=0;
              while [ "$k" -lt "$SHARDS" ]; do dirs="$dirs /runs/shard-$k-of-$SHARDS"; k=$((k + 1)); done;
              exec swpc merge $dirs --out /runs/merged
          volumeMounts:
            - name: runs
              mountPath: /runs
      volumes:
        - name: runs
          persistentVolumeClaim:
            claimName: swpc-runs
