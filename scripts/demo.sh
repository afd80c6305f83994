#!/usr/bin/env bash
# The main job on the bundled default: installs, builds, then replays a
# recorded webcam clip (../shared/data/video/webcam/video14.wmv) through the
# whole pipeline, paced like a camera, to an avatar video (out/avatar.mp4) and
# an RTP/H.264 stream (rtp://127.0.0.1:5004, described by out/stream.sdp)
# that a real ffmpeg receives into out/rtp_received.mkv.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j"$(nproc)" --target toonface

data="${TOONFACE_DATA:-$(pwd)/../shared/data}"
clip="${1:-$data/video/webcam/video14.wmv}"
mkdir -p out
rm -f out/stream.sdp out/rtp_received.mkv

build/daemon/toonface replay "$clip" --realtime \
  --output out/avatar.mp4 --output rtp://127.0.0.1:5004 --sdp out/stream.sdp &
sender=$!
for _ in $(seq 100); do [ -s out/stream.sdp ] && break; sleep 0.1; done
ffmpeg -nostdin -loglevel fatal -protocol_whitelist file,udp,rtp -i out/stream.sdp \
  -c copy out/rtp_received.mkv &
receiver=$!
wait "$sender"
sleep 0.5
kill -INT "$receiver" 2>/dev/null || true
wait "$receiver" || true

for f in out/avatar.mp4 out/rtp_received.mkv; do
  echo "$f: $(ffprobe -v error -count_frames -select_streams v:0 \
    -show_entries stream=codec_name,width,height,r_frame_rate,nb_read_frames -of csv=p=0 "$f")"
done
echo "watch the stream live next time with: ffplay -protocol_whitelist file,udp,rtp out/stream.sdp"
