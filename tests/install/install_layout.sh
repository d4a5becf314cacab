#!/usr/bin/env bash
# Installs a configured and built tree the way debhelper and Yocto do
# (DESTDIR=... cmake --install BUILD --prefix PREFIX) and checks the result:
#   - nothing lands under PREFIX/etc or /usr/local: configuration in /etc;
#   - every systemd unit's Exec* programs exist and are executable in the
#     tree, and `systemd-analyze verify --root` accepts every unit there;
#   - sysusers, udev rules and units are in the configured directories;
#   - an install into another prefix than the configured one is refused
#     and writes nothing (the units would name programs elsewhere).
#
# usage: tests/install/install_layout.sh BUILD PREFIX UNITDIR SYSUSERSDIR UDEVRULESDIR SYSCONFDIR
set -euo pipefail

build=$1 prefix=$2 unitdir=$3 sysusersdir=$4 udevrulesdir=$5 sysconfdir=$6
scratch=$(mktemp -d "${TMPDIR:-/tmp}/marq-install.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
dest=$scratch/dest
failures=0
check() {
    local what=$1
    shift
    if "$@"; then echo "ok   $what"; else echo "FAIL $what" >&2; failures=$((failures + 1)); fi
}

DESTDIR=$dest cmake --install "$build" --prefix "$prefix" >"$scratch/install.log" ||
    { cat "$scratch/install.log" >&2; echo "FAIL cmake --install" >&2; exit 1; }
echo "installed $(find "$dest" -type f | wc -l) files into DESTDIR with --prefix $prefix"

check "nothing under $prefix/etc" test ! -e "$dest$prefix/etc"
[ "$prefix" = /usr/local ] || check "nothing under /usr/local" test ! -e "$dest/usr/local"
check "the configuration is in $sysconfdir/marq" test -f "$dest$sysconfdir/marq/marqd.yaml"
check "the demo configuration is in $prefix/share/marq" test -f "$dest$prefix/share/marq/demo.yaml"
check "no unit renders the demo first" sh -c "! grep -rq 'synth --demo' '$dest$unitdir'"
check "the sysusers file is in $sysusersdir" test -f "$dest$sysusersdir/marq.conf"
has_rules() { compgen -G "$dest$udevrulesdir/*.rules" >/dev/null; }
check "the udev rules are in $udevrulesdir" has_rules

mapfile -t units < <(find "$dest$unitdir" -maxdepth 1 -name '*.service' | LC_ALL=C sort)
check "units are installed in $unitdir" test ${#units[@]} -gt 0
stray=$(find "$dest" -name '*.service' ! -path "$dest$unitdir/*" | head -n1)
check "no unit outside $unitdir${stray:+ ($stray)}" test -z "$stray"

# Exec lines: the first word after the prefixes systemd allows (@-:+!).
for unit in "${units[@]}"; do
    name=${unit##*/}
    while IFS= read -r line; do
        cmd=${line#*=}
        cmd=${cmd#"${cmd%%[!@:+!-]*}"}
        program=${cmd%% *}
        check "$name: ${line%%=*} $program is an executable in the tree" test -x "$dest$program"
    done < <(grep -E '^Exec[A-Za-z]*=' "$unit")
done

# systemd-analyze verify against the tree: it needs the targets units are
# ordered against, which the host's systemd provides.
root=$scratch/root
cp -a "$dest" "$root"
mkdir -p "$root/usr/lib/systemd/system"
for t in /lib/systemd/system/*.target /usr/lib/systemd/system/*.target; do
    [ -e "$t" ] && [ ! -e "$root/usr/lib/systemd/system/${t##*/}" ] && cp -a "$t" "$root/usr/lib/systemd/system/"
done
for unit in "${units[@]}"; do
    name=${unit##*/}
    if out=$(systemd-analyze verify --root="$root" "$name" 2>&1); then
        check "$name: systemd-analyze verify" true
    else
        printf '%s\n' "$out" >&2
        check "$name: systemd-analyze verify" false
    fi
done

other=$scratch/other
if DESTDIR=$other cmake --install "$build" --prefix /opt/marq-elsewhere >"$scratch/other.log" 2>&1; then
    check "an install into another prefix is refused" false
else
    check "an install into another prefix is refused" grep -q "configured for the prefix" "$scratch/other.log"
fi
check "the refused install wrote nothing" test -z "$(find "$other" -type f 2>/dev/null | head -n1)"

if [ "$failures" -gt 0 ]; then
    echo "$failures check(s) failed" >&2
    exit 1
fi
echo "all checks passed"
