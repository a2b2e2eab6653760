# Ray cluster launcher config: an on-premise cluster of machines you can ssh into, for
# soccer train --engine rllib (docs/training.md, "RLlib: training beyond one machine").
#
#   ray up configs/cluster/onprem.yaml          # from the checkout's root
#   ray exec configs/cluster/onprem.yaml \
#     'cd ~/soccer-env && soccer train --engine rllib --config configs/train/rllib_3v3.toml \
#        --address auto --out ~/runs --set num_env_runners=22'
#   ray rsync-down configs/cluster/onprem.yaml ~/runs/rllib_3v3__s0 runs/
#   ray down configs/cluster/onprem.yaml
#
# Replace the addresses and the ssh user; every machine needs Python >= 3.10 and pip.
# The learner runs in the driver on the head node; each env runner takes one CPU
# somewhere in the cluster, so num_env_runners can go up to the cluster's CPUs minus one.
cluster_name: soccer-rllib

provider:
  type: local
  head_ip: 192.168.1.10
  worker_ips: [192.168.1.11, 192.168.1.12]

auth:
  ssh_user: ubuntu
  # ssh_private_key: ~/.ssh/id_rsa

# the local provider uses all the listed workers
max_workers: 2
upscaling_speed: 1.0
idle_timeout_minutes: 5

# the checkout goes to every node at the same path, so opponents given as
# sb3:PATH / rllib:PATH under it resolve on every env runner
file_mounts:
  "~/soccer-env": "."
rsync_exclude: ["**/.git", "**/.git/**", "runs/**", ".ci-venv/**", "**/__pycache__"]

# torch first, pinned to the CPU wheel as in .ci/run, then the project with the extra
setup_commands:
  - python3 -m pip install --quiet torch==2.13.0
  - python3 -m pip install --quiet -e "$HOME/soccer-env[rllib]"

head_start_ray_commands:
  - ray stop
  - ulimit -c unlimited; ray start --head --port=6379 --autoscaling-config=~/ray_bootstrap_config.yaml --include-dashboard=false

worker_start_ray_commands:
  - ray stop
  - ray start --address=$RAY_HEAD_IP:6379
