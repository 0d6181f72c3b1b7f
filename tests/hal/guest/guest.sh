# Shared by the tests that boot Debian's own kernel under qemu (gpio_sim/run.sh, aloop/run.sh):
# source it, put files in "$extra" (the guest's root on top of the prepared busybox initramfs),
# write "$extra/init", then guest_boot. OUT is the folder gpio_sim/prepare.sh prepared.
#   guest_begin              a work folder ($work, removed on exit) and an empty $extra
#   guest_add_program FILE [NAME]   FILE into /test (as NAME), with the shared libraries it needs
#                            (the host's: the guest's userland is the same Debian)
#   guest_init_end MARKER    the end of an init script: prints "MARKER $rc" and powers the guest
#                            off through isa-debug-exit with rc (0 or 1)
#   guest_boot OUT SMP SECONDS MARKER   packs, boots, and returns 0 when the guest said MARKER 0;
#                            the console is in "$work/console.log"
guest_begin() {
    work=$(mktemp -d)
    trap 'rm -rf "$work"' EXIT
    extra="$work/extra"
    mkdir -p "$extra/test"
}

guest_add_program() {
    local file=$1 name=${2:-$(basename "$1")}
    cp "$file" "$extra/test/$name"
    { ldd "$file" 2>/dev/null || true; } | awk '$2 == "=>" && $3 ~ /^\// {print $3} $1 ~ /^\// {print $1}' |
        while read -r lib; do
            mkdir -p "$extra$(dirname "$lib")"
            cp -L "$lib" "$extra$lib"
        done
}

guest_init_end() {
    cat <<END
echo "$1 \$rc"
if [ \$rc -eq 0 ]; then v='\\000'; else v='\\001'; fi
printf "\$v" | dd of=/dev/port bs=1 seek=244 count=1 2>/dev/null
sleep 5
END
}

guest_boot() {
    local out=$1 smp=$2 seconds=$3 marker_name=$4
    chmod +x "$extra/init"
    (cd "$extra" && find . | cpio -o -H newc --quiet | gzip -1 >"$work/extra.cpio.gz")
    cat "$out/initramfs-base.cpio.gz" "$work/extra.cpio.gz" >"$work/initramfs.cpio.gz"
    local code=0
    timeout "$seconds" qemu-system-x86_64 -machine pc,accel=tcg -m 512 -smp "$smp" -nic none -nographic \
        -no-reboot -kernel "$out/vmlinux" -initrd "$work/initramfs.cpio.gz" \
        -append 'console=ttyS0 panic=-1 quiet' -device isa-debug-exit,iobase=0xf4,iosize=0x04 \
        -fw_cfg name=etc/sercon-port,string=0 </dev/null >"$work/console.log" 2>&1 || code=$?
    local marker
    marker=$(tr -d '\r' <"$work/console.log" | awk -v m="$marker_name" '$1 == m {print $2}' | tail -n 1)
    # isa-debug-exit: qemu exits (v << 1) | 1 — 1 for pass, 3 for fail.
    if [ "$code" -eq 1 ] && [ "$marker" = "0" ]; then
        return 0
    fi
    echo "guest run failed: qemu exit $code, result '${marker:-none}'"
    tr -d '\r' <"$work/console.log" | tail -n 30
    return 1
}
