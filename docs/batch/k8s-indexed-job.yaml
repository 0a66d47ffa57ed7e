# Kubernetes Indexed Job recipe: one completion index per manifest job (set completions and
# parallelism to the job count, `talkinghead batch jobs.jsonl --dry-run | wc -l`).
# Exit code 2 (bad input) fails that index for good (podFailurePolicy FailIndex); any other
# failure is retried up to backoffLimitPerIndex times. The manifest and the data live on a
# shared volume; outputs written there are atomic, so a retried pod never sees half a result.
apiVersion: batch/v1
kind: Job
metadata:
  name: talkinghead-batch
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2
  maxFailedIndexes: 4
  podFailurePolicy:
    rules:
      - action: FailIndex
        onExitCodes:
          containerName: talkinghead
          operator: In
          values: [2]
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: talkinghead
          image: talkinghead:latest
          command:
            - sh
            - -c
            - exec talkinghead batch /data/jobs.jsonl --index "$JOB_COMPLETION_INDEX"
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: talkinghead-data
