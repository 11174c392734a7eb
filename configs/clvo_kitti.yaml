# CL-VO on KITTI odometry, the paper's settings (Sec. IV-D): train 00 01 02 08 09, test the rest.
model:
  name: clvo
  size: full
data:
  root: data/kitti_odometry
  train: ["00", "01", "02", "08", "09"]
  val: ["03", "04", "05", "06", "07", "10"]
  per_sequence: 10
  min_len: 5
  max_len: 10
  batch_size: 4
loss:
  delta: 1.0
  zeta: 100.0
curriculum:
  preset: ga-cl
  window: 2
  max_epochs: 200
  patience: 10
lr: 0.001
out: runs/clvo_kitti
