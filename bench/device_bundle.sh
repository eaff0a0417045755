#!/usr/bin/env bash
# Packs built binaries and the shared libraries they need (except glibc's own) into one folder,
# so they run on a machine that has a GPU driver but none of Debian's packages:
#   bench/device_bundle.sh BUILD_DIR OUT_DIR [binary ...]
# There: LD_LIBRARY_PATH=OUT_DIR/lib OUT_DIR/bin/radiosity ... (a Vulkan loader must be present
# too; Debian's libvulkan1 unpacked with dpkg -x serves).
set -euo pipefail
build=$1 out=$2
shift 2
bins=("$@")
[ ${#bins[@]} -gt 0 ] || bins=(radiosity tests/compute_tests tests/raster_tests)
rm -rf "$out" && mkdir -p "$out/bin" "$out/lib"
for b in "${bins[@]}"; do
  cp "$build/$b" "$out/bin/"
  ldd "$build/$b" | awk '/=> \//{print $3}' | while read -r lib; do
    case "$(basename "$lib")" in
      libc.so*|libm.so*|libpthread.so*|libdl.so*|librt.so*|ld-linux*|libvulkan.so*) ;;
      *) cp -L "$lib" "$out/lib/" ;;
    esac
  done
done
strip --strip-unneeded "$out"/bin/* "$out"/lib/* 2>/dev/null || true
du -sh "$out"
