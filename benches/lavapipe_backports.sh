#!/usr/bin/env bash
# Mesa's lavapipe from Debian bookworm-backports, next to the system's, without
# installing it: the packages are fetched with a private apt state into
# target/lavapipe-backports/ and unpacked there; the command runs with the Vulkan loader
# pointed at that driver. lavapipe's speed changes a lot between Mesa releases (see
# docs/performance.md); this measures a newer one on a Debian 12 machine.
#   benches/lavapipe_backports.sh COMMAND...   e.g. ./target/release/strahl bench s.toml
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
D="$ROOT/target/lavapipe-backports"
LIB="$D/root/usr/lib/x86_64-linux-gnu"
if [ ! -f "$LIB/libvulkan_lvp.so" ]; then
  mkdir -p "$D/lists/partial" "$D/cache/archives/partial" "$D/parts" "$D/debs"
  cat > "$D/parts/backports.sources" <<SRC
Types: deb
URIs: http://deb.debian.org/debian
Suites: bookworm-backports
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
  APT=(-o Dir::Etc::SourceList=/dev/null -o Dir::Etc::SourceParts="$D/parts"
       -o Dir::State::Lists="$D/lists" -o Dir::Cache="$D/cache" -o Debug::NoLocking=1)
  echo "lavapipe_backports: fetching mesa-vulkan-drivers from bookworm-backports" >&2
  apt-get "${APT[@]}" update -qq
  # The driver and the libdrm it needs (newer than bookworm's).
  (cd "$D/debs" && apt-get "${APT[@]}" download mesa-vulkan-drivers libdrm2 libdrm-amdgpu1 2>&1 \
    | grep -v '^W: Download is performed unsandboxed' >&2 || true)
  ls "$D"/debs/mesa-vulkan-drivers_*.deb >/dev/null
  for deb in "$D"/debs/*.deb; do dpkg-deb -x "$deb" "$D/root"; done
  sed "s|\"library_path\": \"[^\"]*\"|\"library_path\": \"$LIB/libvulkan_lvp.so\"|" \
    "$D/root/usr/share/vulkan/icd.d/lvp_icd.json" > "$D/lvp_icd.json"
fi
export VK_DRIVER_FILES="$D/lvp_icd.json" VK_ICD_FILENAMES="$D/lvp_icd.json"
export LD_LIBRARY_PATH="$LIB${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export NODEVICE_SELECT=1
exec "$@"
