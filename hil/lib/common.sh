# shellcheck shell=bash
# Shared helpers for the hil/ scripts (sourced, not run).
# Paths, logging and the run-time resolution of the Debian arm64 kernel.

hil_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
top=$(cd "$hil_dir/.." && pwd)
cache_root=${MARQ_HIL_CACHE:-$HOME/.cache/marq/hil}
build_aarch64=${MARQ_BUILD_AARCH64:-$top/build-aarch64}
build_host=${MARQ_BUILD_HOST:-$top/build}
# apt's package lists: answers taken from apt are cached until they change.
apt_lists=${MARQ_APT_LISTS:-/var/lib/apt/lists}
# Where the arm64 multiarch files the board copies in come from: the host's
# own root (Debian multiarch, scripts/setup-cross), a stand-in tree in the
# cache steps' tests.
arm64_sysroot=${MARQ_ARM64_SYSROOT:-}
arm64_libdirs=("$top/build-aarch64-deps/usr/lib/aarch64-linux-gnu"
    "$arm64_sysroot/usr/lib/aarch64-linux-gnu" "$arm64_sysroot/lib/aarch64-linux-gnu")

# Tag messages with the running script's name.
hil_prog=$(basename "$0")

log() { printf '%s: %s\n' "$hil_prog" "$*" >&2; }
die() { printf '%s: error: %s\n' "$hil_prog" "$*" >&2; exit 1; }

# The kernel ABI that the linux-image-arm64 metapackage points at today
# (e.g. 6.1.0-58-arm64). bookworm-security keeps only the newest ABI, so this
# is looked up at run time, never written down.
kernel_abi() {
    local dep
    dep=$(apt-cache depends linux-image-arm64:arm64 2>/dev/null |
        sed -n 's/^ *Depends: linux-image-\([0-9][^:]*-arm64\)\(:arm64\)\?$/\1/p' | head -n1)
    [ -n "$dep" ] || die "cannot resolve the arm64 kernel: 'apt-cache depends linux-image-arm64:arm64' names no linux-image-*-arm64 (is the arm64 architecture enabled and apt-get update run?)"
    printf '%s\n' "$dep"
}

# The candidate version of a package (e.g. 6.1.194-1), or nothing.
candidate() { apt-cache policy "$1" 2>/dev/null | sed -n 's/^ *Candidate: //p' | grep -vx '(none)'; }

# Sets kabi, kver and bbver (busybox-static:arm64) from apt. apt-cache takes
# over a second per call with two architectures, so the answers are kept in
# the cache until apt's package lists change (apt-get update), which is the
# only time they can change. Exported to child scripts as HIL_*.
apt_facts() {
    local f=$cache_root/apt-facts.env
    if [ -n "${HIL_KABI:-}" ] && [ -n "${HIL_KVER:-}" ] && [ -n "${HIL_BBVER:-}" ]; then
        :
    elif [ -f "$f" ] && [ -z "$(find "$apt_lists" -maxdepth 1 -newer "$f" -print -quit)" ]; then
        # shellcheck disable=SC1090 # written by the branch below
        . "$f"
    else
        HIL_KABI=$(kernel_abi)
        HIL_KVER=$(candidate "linux-image-$HIL_KABI:arm64")
        [ -n "$HIL_KVER" ] || die "apt knows no version of linux-image-$HIL_KABI:arm64"
        HIL_BBVER=$(candidate busybox-static:arm64)
        [ -n "$HIL_BBVER" ] || die "apt knows no busybox-static:arm64 (is the arm64 architecture enabled?)"
        mkdir -p "$cache_root"
        printf 'HIL_KABI=%q\nHIL_KVER=%q\nHIL_BBVER=%q\n' "$HIL_KABI" "$HIL_KVER" "$HIL_BBVER" >"$f.tmp"
        mv "$f.tmp" "$f"
    fi
    export HIL_KABI HIL_KVER HIL_BBVER
    kabi=$HIL_KABI kver=$HIL_KVER bbver=$HIL_BBVER
}

# The cache directory of one kernel: everything derived from it lives here.
kernel_cache() { printf '%s/kernel-%s_%s\n' "$cache_root" "$1" "$2"; }

# Sets kabi, kver (and bbver) and kcache for the current kernel.
resolve_kernel() {
    apt_facts
    kcache=$(kernel_cache "$kabi" "$kver")
}

# Makes arm64 programs run on the host through qemu-user (binfmt_misc,
# mounted if needed): the maintainer scripts of arm64 packages that
# make-rootfs and make-image install.
binfmt_aarch64() {
    command -v update-binfmts >/dev/null || die "update-binfmts is missing: run hil/board/host-packages"
    if [ ! -e /proc/sys/fs/binfmt_misc/register ]; then
        log "mounting binfmt_misc (maintainer scripts of arm64 packages run through qemu-user)"
        mount -t binfmt_misc binfmt_misc /proc/sys/fs/binfmt_misc ||
            die "cannot mount binfmt_misc: run as root"
    fi
    [ -e /proc/sys/fs/binfmt_misc/qemu-aarch64 ] || update-binfmts --enable qemu-aarch64 ||
        die "cannot register qemu-aarch64 with binfmt_misc (qemu-user-static, binfmt-support)"
}

# Hash of the contents of files, for cache keys.
hash_files() { sha256sum "$@" | cut -d' ' -f1 | sha256sum | cut -c1-16; }

# Hash of standard input, for cache keys made of text (versions, lists).
hash_text() { sha256sum | cut -c1-16; }

# "PACKAGE VERSION" lines: the candidate version of each arm64 package in the
# host's apt lists (the suites the board's root filesystem comes from). Kept
# in the cache until the lists change, like apt_facts: one apt-cache call
# takes seconds with two architectures.
apt_candidates() {
    local f
    f=$cache_root/apt-candidates-$(printf '%s\n' "$@" | hash_text).txt
    if [ ! -f "$f" ] || [ -n "$(find "$apt_lists" -maxdepth 1 -newer "$f" -print -quit)" ]; then
        mkdir -p "$cache_root"
        apt-cache policy "${@/%/:arm64}" 2>/dev/null | awk '
            /^[^ ].*:$/ { sub(/:arm64:$|:$/, ""); name = $0 }
            /^ *Candidate: / { print name, $2 }' >"$f.tmp.$$"
        [ "$(wc -l <"$f.tmp.$$")" -eq $# ] ||
            { rm -f "$f.tmp.$$"; die "apt knows no candidate for some of: $* (arm64; is apt-get update run?)"; }
        ! grep -q ' (none)$' "$f.tmp.$$" ||
            { rm -f "$f.tmp.$$"; die "apt has no arm64 candidate for: $(grep ' (none)$' "$f.tmp.$$" | cut -d' ' -f1 | tr '\n' ' ')"; }
        mv "$f.tmp.$$" "$f"
    fi
    cat "$f"
}

# "SONAME PATH" lines: the shared-library closure of the given arm64 ELF
# files, each NEEDED entry resolved like the guest's loader would, from
# arm64_libdirs. Both the board's images copy from it and key on it, so a
# library updated on the host rebuilds them.
lib_closure() {
    local -A seen=()
    local queue=("$@") f soname dir found
    while [ ${#queue[@]} -gt 0 ]; do
        f=${queue[0]}
        queue=("${queue[@]:1}")
        for soname in $(aarch64-linux-gnu-readelf -d "$f" | sed -n 's/.*(NEEDED).*\[\(.*\)\]$/\1/p'); do
            [ -z "${seen[$soname]:-}" ] || continue
            seen[$soname]=1
            found=
            for dir in "${arm64_libdirs[@]}"; do
                if [ -e "$dir/$soname" ]; then found=$dir/$soname; break; fi
            done
            [ -n "$found" ] || die "$f needs $soname, which is in none of: ${arm64_libdirs[*]}"
            printf '%s %s\n' "$soname" "$found"
            queue+=("$found")
        done
    done
}

# Whether a file is an ELF object (programs and libraries, not scripts).
is_elf() { [ "$(head -c 4 "$1" | od -An -tx1 | tr -d ' ')" = 7f454c46 ]; }

# Hash of a directory tree: names, modes, link targets and contents.
hash_tree() {
    tar --sort=name --mtime=@0 --owner=0 --group=0 --numeric-owner -cf - -C "$1" . | hash_text
}

# Runs the rest of the calling script under an exclusive lock of one cache
# step, so that two runs of a step never build into the same files and a
# step may sweep its own stale partial files. Released at exit.
lock_step() {
    mkdir -p "$cache_root"
    exec {lock_fd}>"$cache_root/.lock-$1"
    flock "$lock_fd"
}
