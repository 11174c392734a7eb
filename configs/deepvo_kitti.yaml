# DeepVO on KITTI with the relative loss only (the baseline); curriculum=ga-cl gives DeepVO+GA-CL.
model:
  name: deepvo
  size: full
data:
  root: data/kitti_odometry
  train: ["00", "01", "02", "08", "09"]
  val: []
  val_from_train: 0.1  # validation: the last tenth of each training sequence, never trained on
  test: ["03", "04", "05", "06", "07", "10"]  # the paper's test sequences, seen only by clvo eval / reproduce
  fit: resize  # KITTI's 1241x376, 1242x375 and 1226x370 stretched to the input; crop keeps pixels square (intrinsics in frames.json)
  per_sequence: 10
  min_len: 5
  max_len: 10
  batch_size: 4
loss:
  delta: 1.0
  zeta: 100.0
curriculum:
  preset: relative
  window: 2
  max_epochs: 200
  patience: 10
lr: 0.001
out: runs/deepvo_kitti
