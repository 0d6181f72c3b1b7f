#!/usr/bin/env bash
# keyrig's Debian packages as a user gets them (scripts/package: amd64, armhf, arm64). Each is
# checked as dpkg sees it — its architecture, its dependencies (found by dpkg-shlibdeps), its
# conffiles —, then unpacked into a scratch root (dpkg -x) and run from there: the amd64 binary
# natively, the armhf and arm64 ones under qemu-user with Debian's multiarch libraries, each
# `keyrig --version` and `keyrig check` of an example show and rig from the package's own
# docs. The amd64 package is also installed into a scratch dpkg database (dpkg --root), which
# checks its control data the way apt does. The systemd units must start the packaged binary
# with the options of their /etc/default files.
#   package_deb_test.sh SOURCE_DIR
set -euo pipefail
src=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() {
    echo "FAIL: $*" >&2
    exit 1
}
# Fresh packages from the current sources (incremental: nothing is rebuilt when nothing changed).
"$src/scripts/package" amd64 armhf arm64
version=$(sed -nE 's/^project\(keyrig VERSION ([0-9.]+).*/\1/p' "$src/CMakeLists.txt")
[ -n "$version" ] || fail "no version in CMakeLists.txt"

declare -A runner=([amd64]="" [armhf]="qemu-arm" [arm64]="qemu-aarch64")
declare -A machine=([amd64]="x86-64" [armhf]="ARM, EABI5" [arm64]="ARM aarch64")
for arch in amd64 armhf arm64; do
    deb="$src/build/packages/keyrig_${version}_${arch}.deb"
    [ -f "$deb" ] || fail "no $deb"
    [ "$(dpkg-deb -f "$deb" Package)" = keyrig ] || fail "$deb: not the keyrig package"
    [ "$(dpkg-deb -f "$deb" Architecture)" = "$arch" ] || fail "$deb: Architecture $(dpkg-deb -f "$deb" Architecture)"
    depends=$(dpkg-deb -f "$deb" Depends)
    names=$(tr ',' '\n' <<<"$depends" | sed -E 's/^ +//; s/ .*//')
    for lib in libmodbus5 libgpiod2 libmosquitto1 libsndfile1 libasound2 libltc11 libc6 libstdc++6; do
        grep -qxF "$lib" <<<"$names" || fail "$deb: Depends lacks $lib ($depends)"
    done
    dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles >"$work/conffiles"
    grep -qx /etc/default/keyrig-serve "$work/conffiles" || fail "$deb: /etc/default/keyrig-serve is not a conffile"

    root="$work/root-$arch"
    dpkg -x "$deb" "$root"
    for f in usr/bin/keyrig usr/lib/systemd/system/keyrig-serve.service usr/lib/systemd/system/keyrig-play.service \
        etc/default/keyrig-serve etc/default/keyrig-play usr/share/doc/keyrig/README.md usr/share/doc/keyrig/mqtt.md \
        usr/share/doc/keyrig/examples/animatronic-head.json usr/share/doc/keyrig/examples/ptp/ptp4l-player.conf; do
        [ -e "$root/$f" ] || fail "$deb: no /$f"
    done
    file -b "$root/usr/bin/keyrig" | grep -q "${machine[$arch]}" || fail "$deb: keyrig is $(file -b "$root/usr/bin/keyrig")"
    unit="$root/usr/lib/systemd/system/keyrig-serve.service"
    grep -qx 'ExecStart=/usr/bin/keyrig serve $KEYRIG_SERVE_OPTIONS' "$unit" || fail "$deb: $(grep ExecStart "$unit")"
    grep -qx 'EnvironmentFile=/etc/default/keyrig-serve' "$unit" || fail "$deb: the unit's EnvironmentFile"
    grep -q '^KEYRIG_SERVE_OPTIONS=".*--rig .*--shows ' "$root/etc/default/keyrig-serve" ||
        fail "$deb: /etc/default/keyrig-serve sets no options"

    # Run from the scratch root (the armhf and arm64 binaries under qemu-user: the multiarch
    # dynamic loader and libraries are the host's, as they are a Raspberry Pi's own).
    keyrig=("$root/usr/bin/keyrig")
    [ -z "${runner[$arch]}" ] || keyrig=("${runner[$arch]}" "$root/usr/bin/keyrig")
    out=$("${keyrig[@]}" --version) || fail "$arch: keyrig --version failed"
    grep -q "$version" <<<"$out" || fail "$arch: keyrig --version says '$out', not $version"
    examples="$root/usr/share/doc/keyrig/examples"
    "${keyrig[@]}" check "$examples/animatronic-head.json" --rig "$examples/animatronic-head.bench.rig.json" \
        >"$work/check.out" 2>&1 || fail "$arch: keyrig check of the packaged example: $(cat "$work/check.out")"
    # And a bad show is still exit 2 with the place named.
    printf '{"keyrig": 1, "channels": [{"name": "jaw"}]}' >"$work/bad.json"
    set +e
    "${keyrig[@]}" check "$work/bad.json" >"$work/bad.out" 2>&1
    code=$?
    set -e
    [ "$code" -eq 2 ] && grep -q "bad.json" "$work/bad.out" || fail "$arch: a bad show: exit $code, $(cat "$work/bad.out")"
    echo "ok: $arch: $(basename "$deb") ($(stat -c %s "$deb") bytes) — $out, check passes${runner[$arch]:+ (under ${runner[$arch]})}"
done

# dpkg itself installs the amd64 package into a scratch root (no maintainer scripts to run; the
# libraries it depends on are not in that root, hence --force-depends).
droot="$work/dpkg-root"
mkdir -p "$droot/var/lib/dpkg/info" "$droot/var/lib/dpkg/updates"
touch "$droot/var/lib/dpkg/status" "$droot/var/lib/dpkg/available"
dpkg --root="$droot" --force-depends --force-not-root -i "$src/build/packages/keyrig_${version}_amd64.deb" \
    >"$work/dpkg.out" 2>&1 || fail "dpkg --root -i: $(cat "$work/dpkg.out")"
dpkg --root="$droot" -s keyrig | grep -qx 'Status: install ok installed' || fail "dpkg --root: not installed"
[ -x "$droot/usr/bin/keyrig" ] || fail "dpkg --root: no /usr/bin/keyrig"
"$droot/usr/bin/keyrig" --version >/dev/null || fail "dpkg --root: keyrig --version"
echo "ok: dpkg --root installs keyrig_${version}_amd64.deb ($(dpkg --root="$droot" -L keyrig | wc -l) paths)"
