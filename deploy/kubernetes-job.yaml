# A sweep as a Kubernetes Indexed Job: each pod runs one shard, named by JOB_COMPLETION_INDEX
# (set by Kubernetes) of --shard-count (the Job's completions); the folder is a shared volume.
# Merge once the Job has completed:
#
#     kubectl apply -f deploy/kubernetes-job.yaml
#     kubectl wait --for=condition=complete job/taskilc-sweep --timeout=2h
#     kubectl run taskilc-merge --rm -i --restart=Never --image=taskilc:latest \
#       --overrides='{"spec":{"volumes":[{"name":"sweep","persistentVolumeClaim":{"claimName":"taskilc-sweep"}}],"containers":[{"name":"m","image":"taskilc:latest","args":["sweep","merge","/sweep/out"],"volumeMounts":[{"name":"sweep","mountPath":"/sweep"}]}]}}'
#
# The image holds the taskilc binary (`cargo install --path crates/taskilc-cli`) and the sweep
# file at /sweep/bound.toml on the claim below.
apiVersion: batch/v1
kind: Job
metadata:
  name: taskilc-sweep
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: taskilc:latest
          args: ["sweep", "/sweep/bound.toml", "--out", "/sweep/out", "--shard-count", "16", "--quiet"]
          resources:
            requests:
              cpu: "2"
              memory: 256Mi
          volumeMounts:
            - name: sweep
              mountPath: /sweep
      volumes:
        - name: sweep
          persistentVolumeClaim:
            claimName: taskilc-sweep
