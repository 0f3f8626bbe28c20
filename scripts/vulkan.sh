# Sourced by scripts/test and scripts/run: make sure a Vulkan driver is there.
#
# The renderer and the GPU solver need a Vulkan adapter. On a machine without a GPU, Mesa's
# software driver (lavapipe, Debian package mesa-vulkan-drivers) serves: it is installed
# here when no Vulkan driver is found and apt is available (as root); otherwise this stops
# and names what to install.

# True when either ICD folder holds a driver manifest (`ls a b` fails when one folder is
# missing, so each is tested on its own).
have_icd() {
  compgen -G '/usr/share/vulkan/icd.d/*.json' >/dev/null ||
    compgen -G '/etc/vulkan/icd.d/*.json' >/dev/null
}

if ! have_icd; then
  if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
    echo "$0: no Vulkan driver found; installing mesa-vulkan-drivers (lavapipe)" >&2
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq mesa-vulkan-drivers libvulkan1 >/dev/null
  else
    echo "$0: no Vulkan driver found. Install one: on Debian/Ubuntu" >&2
    echo "  sudo apt-get install mesa-vulkan-drivers libvulkan1   (lavapipe, CPU)" >&2
    echo "or your GPU vendor's Vulkan driver, then run this again." >&2
    exit 1
  fi
fi

# Mesa warns on every device open without a runtime dir; give it one.
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  export XDG_RUNTIME_DIR="${TMPDIR:-/tmp}/repose-xdg-$(id -u)"
  mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
fi
