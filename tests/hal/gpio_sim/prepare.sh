#!/usr/bin/env bash
# One-time set-up of a real kernel GPIO chip for tests (see ../shared/recipes/gpio-sim-qemu.md):
# Debian 12's own kernel (which lacks CONFIG_GPIO_SIM) plus the kernel's gpio-sim driver built
# out of tree from the same version's source, and a busybox initramfs to boot under qemu.
# Everything lands in OUT (the build tree); a second run reuses it.
#   prepare.sh OUT
set -euo pipefail
out=$(realpath -m "$1")
mkdir -p "$out"
stamp="$out/prepared"
if [ -f "$stamp" ]; then
    exit 0
fi
debs="$out/debs"
root="$out/root"
mkdir -p "$debs" "$root"

# The kernel Debian currently ships (its ABI number moves with security updates). With stale
# package lists the version may be gone from the mirror: refresh the lists once and retry.
download() {
    kpkg=$(apt-cache depends linux-image-amd64 | awk '/Depends: linux-image-/{print $2; exit}')
    kver=$(apt-cache show "$kpkg" | awk '/^Version:/{print $2; exit}')
    abi=${kpkg#linux-image-}
    abi=${abi%-amd64}
    echo "gpio-sim: kernel $kpkg $kver"
    rm -f "$debs"/*.deb
    (cd "$debs" && apt-get download -q "$kpkg=$kver" "linux-headers-$abi-amd64=$kver" "linux-headers-$abi-common=$kver" \
        "linux-kbuild-6.1=$kver" "linux-source-6.1=$kver" busybox-static) >"$out/download.log" 2>&1
}
if ! download || [ "$(ls "$debs"/*.deb 2>/dev/null | wc -l)" -ne 6 ]; then
    echo "gpio-sim: download failed; refreshing the package lists and retrying"
    apt-get update -q >/dev/null
    download || { cat "$out/download.log"; exit 1; }
fi
for d in "$debs"/*.deb; do
    dpkg -x "$d" "$root"
done

# The headers' Makefile includes -common by an absolute path: point it into our tree.
headers="$root/usr/src/linux-headers-$abi-amd64"
sed -i "s|include /usr/src/linux-headers-$abi-common/Makefile|include $root/usr/src/linux-headers-$abi-common/Makefile|" \
    "$headers/Makefile"

# gpio-sim and irq_sim from the same source; irq_to_desc() is not exported, generic_handle_irq() is.
module="$out/module"
mkdir -p "$module"
tar -xJf "$root/usr/src/linux-source-6.1.tar.xz" -C "$module" --strip-components=3 \
    linux-source-6.1/drivers/gpio/gpio-sim.c linux-source-6.1/drivers/gpio/gpiolib.h
tar -xJf "$root/usr/src/linux-source-6.1.tar.xz" -C "$module" --strip-components=3 linux-source-6.1/kernel/irq/irq_sim.c
sed -i 's/handle_simple_irq(irq_to_desc(irqnum));/generic_handle_irq(irqnum);/' "$module/irq_sim.c"
printf 'obj-m := gpio-sim-oot.o\ngpio-sim-oot-objs := gpio-sim.o irq_sim.o\n' >"$module/Kbuild"
make -s -C "$headers" M="$module" modules >"$out/module-build.log" 2>&1 || { cat "$out/module-build.log"; exit 1; }

# The uncompressed kernel boots faster (PVH): the XZ payload of vmlinuz.
vmlinuz=$(ls "$root"/boot/vmlinuz-*)
offset=$(grep -abo $'\xfd7zXZ' "$vmlinuz" | head -n 1 | cut -d: -f1)
tail -c +$((offset + 1)) "$vmlinuz" | xz -dc >"$out/vmlinux" 2>/dev/null || true
[ -s "$out/vmlinux" ] || { echo "gpio-sim: could not extract vmlinux from $vmlinuz"; exit 1; }

# The base initramfs: busybox and the two modules. Tests append their own archive.
base="$out/initramfs-base"
rm -rf "$base"
mkdir -p "$base"/{bin,dev,proc,sys,tmp,lib,lib64,usr/lib/x86_64-linux-gnu,modules}
cp "$root/bin/busybox" "$base/bin/busybox"
for applet in sh mount insmod mkdir echo cat sleep dd printf timeout ls; do
    ln -sf busybox "$base/bin/$applet"
done
cp "$(find "$root/lib/modules" -name configfs.ko | head -n 1)" "$base/modules/"
cp "$module/gpio-sim-oot.ko" "$base/modules/"
(cd "$base" && find . | cpio -o -H newc --quiet | gzip -1 >"$out/initramfs-base.cpio.gz")
touch "$stamp"
echo "gpio-sim: ready in $out"
