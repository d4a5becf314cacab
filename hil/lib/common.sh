# Shared helpers for the hil/ scripts (sourced, not run).
# Paths, logging and the run-time resolution of the Debian arm64 kernel.

hil_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
top=$(cd "$hil_dir/.." && pwd)
cache_root=${MARQ_HIL_CACHE:-$HOME/.cache/marq/hil}
build_aarch64=${MARQ_BUILD_AARCH64:-$top/build-aarch64}
build_host=${MARQ_BUILD_HOST:-$top/build}

# Tag messages with the running script's name.
hil_prog=$(basename "$0")

log() { printf '%s: %s\n' "$hil_prog" "$*" >&2; }
die() { printf '%s: error: %s\n' "$hil_prog" "$*" >&2; exit 1; }

# The kernel ABI that the linux-image-arm64 metapackage points at today
# (e.g. 6.1.0-58-arm64). bookworm-security keeps only the newest ABI, so this
# is looked up at every run, never written down.
kernel_abi() {
    local dep
    dep=$(apt-cache depends linux-image-arm64:arm64 2>/dev/null |
        sed -n 's/^ *Depends: linux-image-\([0-9][^:]*-arm64\)\(:arm64\)\?$/\1/p' | head -n1)
    [ -n "$dep" ] || die "cannot resolve the arm64 kernel: 'apt-cache depends linux-image-arm64:arm64' names no linux-image-*-arm64 (is the arm64 architecture enabled and apt-get update run?)"
    printf '%s\n' "$dep"
}

# The Debian package version of that kernel (e.g. 6.1.194-1).
kernel_version() {
    local v
    v=$(apt-cache show "linux-image-$1:arm64" 2>/dev/null | sed -n 's/^Version: //p' | head -n1)
    [ -n "$v" ] || die "apt knows no version of linux-image-$1:arm64"
    printf '%s\n' "$v"
}

# The cache directory of one kernel: everything derived from it lives here.
kernel_cache() { printf '%s/kernel-%s_%s\n' "$cache_root" "$1" "$2"; }

# Sets kabi, kver and kcache for the current kernel. A parent script that
# resolved them already passes them down in HIL_KABI and HIL_KVER.
resolve_kernel() {
    kabi=${HIL_KABI:-$(kernel_abi)}
    kver=${HIL_KVER:-$(kernel_version "$kabi")}
    kcache=$(kernel_cache "$kabi" "$kver")
    export HIL_KABI=$kabi HIL_KVER=$kver
}

# Hash of the contents of files, for cache keys.
hash_files() { sha256sum "$@" | cut -d' ' -f1 | sha256sum | cut -c1-16; }
