# Renders one frame on Kubernetes: an Indexed Job whose pods each take one
# share of the frame's samples (JOB_COMPLETION_INDEX), writing parts to a
# shared volume; then a second Job merges them. Only --samples and merge.
#   kubectl apply -f examples/k8s-indexed-job.yaml
# (the merge Job waits for all 16 parts before it merges).
apiVersion: batch/v1
kind: Job
metadata:
  name: lensbench-frame-parts
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: render
          image: lensbench:latest   # a build of this repository (cargo build --release)
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              SPP=4096; PARTS=16
              PER=$(( (SPP + PARTS - 1) / PARTS ))
              FIRST=$(( JOB_COMPLETION_INDEX * PER ))
              LAST=$(( FIRST + PER )); [ "$LAST" -gt "$SPP" ] && LAST=$SPP
              lensbench render --lens dgauss-50mm --width 3840 --device auto \
                --samples "$FIRST..$LAST" --out "/parts/part-$JOB_COMPLETION_INDEX.exr"
          resources:
            requests:
              cpu: "16"
          volumeMounts:
            - name: parts
              mountPath: /parts
      volumes:
        - name: parts
          persistentVolumeClaim:
            claimName: lensbench-parts   # ReadWriteMany, shared by all pods
---
apiVersion: batch/v1
kind: Job
metadata:
  name: lensbench-frame-merge
spec:
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: merge
          image: lensbench:latest
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              # Wait for every part (a merge of fewer parts is still a valid
              # frame, with fewer samples, but not the one asked for).
              until [ "$(ls /parts/part-*.exr 2>/dev/null | wc -l)" -ge 16 ]; do sleep 10; done
              lensbench merge /parts/part-*.exr --out /parts/frame.exr
          volumeMounts:
            - name: parts
              mountPath: /parts
      volumes:
        - name: parts
          persistentVolumeClaim:
            claimName: lensbench-parts
