# One `ssdo tune` sweep spread over 8 GPUs with a Kubernetes Indexed Job.
#
# Each pod gets JOB_COMPLETION_INDEX (0..7) from Kubernetes; SSDO_SHARDS tells ssdo how many
# shares there are (keep it equal to `completions`). Every pod runs the same command and
# measures only its own share of the candidates (chosen by a hash of each candidate's id, so
# the pods never need to talk). Each writes its own cache; join them afterwards:
#
#   ssdo tune merge /results/shard-*.jsonl --out merged.jsonl
#   ssdo tune --cache merged.jsonl <the same sweep arguments> --report report/
#
# The last command measures nothing that the shards measured on the same adapter model;
# measurements of different adapters stay apart (the adapter is part of every key).
apiVersion: batch/v1
kind: Job
metadata:
  name: ssdo-tune
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 16            # a pod that dies is rerun; its cache resumes where it stopped
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: tune
          image: registry.example.com/ssdo:latest   # an image with ssdo and a Vulkan driver
          env:
            - name: SSDO_SHARDS
              value: "8"
          command: ["/bin/sh", "-c"]
          args:
            - >-
              ssdo tune --scene train --method all --strategy exhaustive --size 1920x1080
              --cache /results/shard-${JOB_COMPLETION_INDEX}.jsonl
              --json /results/shard-${JOB_COMPLETION_INDEX}.json
          resources:
            limits:
              nvidia.com/gpu: 1
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: ssdo-tune-results
