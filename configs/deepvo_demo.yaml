# Tiny DeepVO on `clvo synth --preset demo` data: about 5 minutes on two CPU cores.
# Four short training streets are few enough to memorise; frame strides and mirroring make the
# same street pass at other speeds and the other way round, so the model must read motion from
# the images (without them, validation speed is not learnt at all).
model:
  name: deepvo
  size: tiny
data:
  root: runs/synth-demo
  train: ["00", "01", "02", "03"]
  val: ["04", "05"]
  val_from_train: 0.0
  test: ["06", "07"]  # seen only by clvo eval / clvo reproduce
  per_sequence: 100
  min_len: 5
  max_len: 10
  batch_size: 8
  augment:
    strides: [1, 2]
    mirror: 0.5
loss:
  zeta: 1000.0
lr_decay: 0.88
curriculum:
  preset: ga-cl
  max_epochs: 10
  patience: 10
out: runs/deepvo_demo
