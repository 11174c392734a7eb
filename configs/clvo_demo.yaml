# Tiny CL-VO on `clvo synth --preset demo` data: trains on two CPU cores in minutes.
model:
  name: clvo
  size: tiny
data:
  root: runs/synth-demo
  train: ["00", "01", "02", "03"]
  val: ["04", "05"]
  per_sequence: 10
  min_len: 5
  max_len: 10
  batch_size: 4
curriculum:
  preset: ga-cl
  max_epochs: 6
  patience: 3
out: runs/clvo_demo
