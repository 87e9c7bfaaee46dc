# The batch folder every shard pod and the merge pod mount at /runs. ReadWriteMany, because the
# shard pods may run on different nodes at once: use a storage class that offers it (NFS,
# CephFS, a cloud file store); on a one-node cluster ReadWriteOnce is enough.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: swpc-runs
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 5Gi
