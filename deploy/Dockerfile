# The image deploy/k8s runs: the release binary with the bundled model and wheelchair, which
# swpc finds under /swpc when run from there. Build from the repository root after
# `cargo build --release`:
#
#   docker build -f deploy/Dockerfile -t swpc:latest .
FROM debian:bookworm-slim
WORKDIR /swpc
COPY target/release/swpc /usr/local/bin/swpc
COPY models /swpc/models
