# A sweep as a Kubernetes Indexed Job: 16 pods, each running its shard of the cases (skinbot
# reads JOB_COMPLETION_INDEX; --shards must equal `completions`), writing its part file to a
# shared volume. Build an image with the release binary and the repository at /skinbot, then:
#   kubectl apply -f examples/k8s/sweep-job.yaml
#   skinbot sweep-merge /results   (once the Job is complete, where the volume is mounted)
apiVersion: batch/v1
kind: Job
metadata:
  name: skinbot-sweep
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: skinbot:latest
          workingDir: /skinbot
          command: ["skinbot", "sweep", "sweeps/mass-friction-mc.toml",
                    "-o", "/results", "--shards", "16", "--jobs", "2"]
          resources:
            requests: { cpu: "2" }
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: skinbot-results }
