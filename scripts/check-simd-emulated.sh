#!/usr/bin/env bash
# Runs the SIMD-level identity tests on an emulated AVX-512 CPU, for hosts that lack one.
#
#   scripts/check-simd-emulated.sh [BUILD_DIR] [GTEST_FILTER]
#
# The AVX-512 level (util/simd_level.hpp) runs only where the CPU has AVX-512 F/VL/DQ/BW/CD. On
# an AVX2 or older host this script boots a small Linux in Bochs (Debian's `bochs`, which
# emulates the instructions in software, with IEEE-exact floating point), with an Intel
# Skylake-X CPU model, and runs BUILD_DIR/grainlab_tests there. The tests then see three levels
# (baseline, avx2, avx512) and compare them bit for bit: SimdLevels.*, PassStressSums.* and
# SimdOutputs.* by default. It checks correctness only: timings under an emulator mean nothing.
# It takes tens of minutes (Bochs runs some tens of millions of instructions a second; the
# default filter took 42 to 48 min on an AMD EPYC, family 25 (Zen 3), no AVX-512:
# docs/performance.md, round fourteen).
#
# Needs root once, to install Debian 12's bochs, busybox-static, isolinux, xorriso and cpio.
# The guest kernel is Debian 11's (5.10, downloaded with a private apt list, nothing installed):
# Debian 12's 6.1 finds that Bochs 2.7's CPUID leaf 0xD sizes disagree (2432 against 2688 bytes)
# and turns XSAVE off, and AVX with it; 5.10 warns and keeps the larger size, which is safe. The
# guest kernel saves the registers at a task switch with plain XSAVE (noxsaves noxsaveopt): with
# its default, XSAVES, a task switched away in the middle of a computation came back with wrong
# values under Bochs, at every level, the baseline's SSE included (docs/performance.md, round
# fourteen).
# Everything is written under BUILD_DIR/simd-emulated/; the guest's console is serial.log there.
# GRAINLAB_EMULATED_CPU picks another of Bochs' models with AVX-512 (`bochs -help cpu`: tigerlake,
# corei7_icelake_u, corei3_cnl); GRAINLAB_EMULATION_TIMEOUT_S bounds the emulation (7200 s).
# Exit status: that of grainlab_tests in the guest, or 2 when the guest did not get that far
# (or did not see AVX-512).
set -euo pipefail

build_dir=$(realpath "${1:-build}")
filter=${2:-'SimdLevels.*:PassStressSums.*:SimdOutputs.*'}
cpu_model=${GRAINLAB_EMULATED_CPU:-corei7_skylake_x}
timeout_s=${GRAINLAB_EMULATION_TIMEOUT_S:-7200}
work="$build_dir/simd-emulated"

for binary in grainlab grainlab_tests; do
  [[ -x "$build_dir/$binary" ]] || { echo "error: $build_dir/$binary not built (cmake --build $build_dir)" >&2; exit 2; }
done

packages=(bochs bochsbios vgabios busybox-static isolinux syslinux-common xorriso cpio)
missing=()
for p in "${packages[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if ((${#missing[@]})); then
  ((EUID == 0)) || { echo "error: ${missing[*]} not installed: run this once as root" >&2; exit 2; }
  echo "installing ${missing[*]}"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}" >/dev/null
fi

rm -rf "$work/root" "$work/iso"
mkdir -p "$work"/{apt/lists/partial,apt/cache/archives/partial,apt/parts,root,iso/isolinux}

# The guest kernel: Debian 11's, through a private source list (the host's apt is not touched).
kernel_deb=$(ls "$work"/linux-image-5.10*_amd64.deb 2>/dev/null | head -1 || true)
if [[ -z "$kernel_deb" ]]; then
  cat > "$work/apt/parts/bullseye.sources" <<'EOF'
Types: deb
URIs: http://deb.debian.org/debian
Suites: bullseye
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
  apt_options=(-o APT::Sandbox::User=root -o Dir::Etc::sourcelist=/dev/null -o "Dir::Etc::sourceparts=$work/apt/parts"
               -o "Dir::State::Lists=$work/apt/lists" -o "Dir::Cache=$work/apt/cache")
  apt-get "${apt_options[@]}" update >/dev/null
  image=$(apt-cache "${apt_options[@]}" depends linux-image-amd64 | awk '/Depends: linux-image-5/{print $2; exit}')
  (cd "$work" && apt-get "${apt_options[@]}" download "$image" >/dev/null)
  kernel_deb=$(ls "$work"/linux-image-5.10*_amd64.deb | head -1)
fi
rm -rf "$work/kernel" && dpkg-deb -x "$kernel_deb" "$work/kernel"
cp "$work"/kernel/boot/vmlinuz-* "$work/iso/vmlinuz"

# The guest's root: busybox, the two binaries at their build paths (the tests start grainlab by
# its absolute path) and the shared libraries they load.
root="$work/root"
mkdir -p "$root"/{bin,proc,sys,dev,tmp,etc} "$root$build_dir"
cp /bin/busybox "$root/bin/"
for applet in sh mount poweroff grep tr sleep uname; do ln -s busybox "$root/bin/$applet"; done
cp "$build_dir/grainlab" "$build_dir/grainlab_tests" "$root$build_dir/"
for library in $(ldd "$build_dir/grainlab_tests" "$build_dir/grainlab" | awk '/=>/{print $3} /ld-linux/{print $1}' | sort -u); do
  mkdir -p "$root$(dirname "$library")" && cp -L "$library" "$root$library"
done
cat > "$root/init" <<EOF
#!/bin/sh
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
echo "=== guest kernel: \$(uname -r)"
grep -m1 "model name" /proc/cpuinfo
echo "=== guest flags: \$(grep -m1 flags /proc/cpuinfo | tr ' ' '\n' | grep -E '^(avx2|fma|avx512(f|vl|dq|bw|cd))\$' | tr '\n' ' ')"
cd "$build_dir"
OMP_WAIT_POLICY=passive ./grainlab_tests --gtest_color=no --gtest_filter='$filter'
echo "=== grainlab_tests exit \$?"
sleep 2
poweroff -f
EOF
chmod +x "$root/init"
(cd "$root" && find . | cpio -o -H newc 2>/dev/null | gzip -1 > "$work/iso/initrd.gz")

cp /usr/lib/ISOLINUX/isolinux.bin /usr/lib/syslinux/modules/bios/ldlinux.c32 "$work/iso/isolinux/"
cat > "$work/iso/isolinux/isolinux.cfg" <<'EOF'
default linux
prompt 0
label linux
  kernel /vmlinuz
  append initrd=/initrd.gz console=ttyS0,115200 quiet loglevel=3 mitigations=off noxsaves noxsaveopt
EOF
xorriso -as mkisofs -quiet -o "$work/guest.iso" -b isolinux/isolinux.bin -c isolinux/boot.cat \
  -no-emul-boot -boot-load-size 4 -boot-info-table "$work/iso" 2>/dev/null

# Bochs: no window (the VNC display waits for no viewer), the debugger told to continue, the
# guest's power-off ends the emulator (ACPI soft-off is reported as a panic, hence action=fatal).
cat > "$work/bochsrc" <<EOF
cpu: model=$cpu_model, count=1, ips=200000000
memory: guest=1024, host=1024
romimage: file=/usr/share/bochs/BIOS-bochs-latest
vgaromimage: file=/usr/share/bochs/VGABIOS-lgpl-latest
ata0-master: type=cdrom, path=$work/guest.iso, status=inserted
boot: cdrom
com1: enabled=1, mode=file, dev=$work/serial.log
log: $work/bochs.log
panic: action=fatal
error: action=report
info: action=ignore
debug: action=ignore
clock: sync=none, time0=local
display_library: rfb, options="timeout=0"
speaker: enabled=0
EOF
echo c > "$work/debugger-commands"
rm -f "$work/serial.log"
echo "booting a $cpu_model in Bochs; the guest's console: $work/serial.log (started $(date -u +%H:%M:%S) UTC)"
start=$(date +%s)
timeout "$timeout_s" bochs -q -f "$work/bochsrc" -rc "$work/debugger-commands" > "$work/bochs.stdout" 2>&1 || true
echo "emulation ended after $(( $(date +%s) - start )) s"

serial="$work/serial.log"
[[ -f "$serial" ]] || { echo "error: the guest wrote nothing (see $work/bochs.log)" >&2; exit 2; }
grep -E "^=== guest|model name|tests? from|PASSED|FAILED|OK \]|level|against" "$serial" || true
guest_flags=$(sed -n 's/^=== guest flags: //p' "$serial")
for flag in avx512f avx512dq avx512cd avx512bw avx512vl; do
  grep -qw "$flag" <<<"$guest_flags" || { echo "error: the guest does not run AVX-512 ($flag missing; see $serial)" >&2; exit 2; }
done
status=$(sed -n 's/^=== grainlab_tests exit \([0-9]*\).*/\1/p' "$serial")
[[ -n "$status" ]] || { echo "error: grainlab_tests did not finish in the guest (see $serial)" >&2; exit 2; }
exit "$status"
