# Sourced by the device scripts here and in session19/h100, from the repository root on the
# device machine: unpacks Debian's loader and glvnd (.gl/*.deb) and the bundle
# (.device/gpu.tar.xz, from bench/device_bundle.sh), points the loader at the NVIDIA ICD, and
# sets R (a scratch folder of results), B (the bundled radiosity) and $R/machine.txt (GPU,
# driver, cores, date, version).
R=/tmp/res; mkdir -p $R
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig; tar xJf .device/gpu.tar.xz
export LD_LIBRARY_PATH=$PWD/.gpu/lib VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json XDG_CACHE_HOME=/tmp/xdg
B=$PWD/.gpu/bin/radiosity
{ nvidia-smi --query-gpu=name,driver_version --format=csv,noheader; nproc; date -u; $B --version; } > $R/machine.txt 2>&1
