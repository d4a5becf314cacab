SUMMARY = "marq handheld: a portable AR client with camera, display and keys"
DESCRIPTION = "marqd on the display with its widgets, keys and touch input \
(evdev); read-only root, data partition at /var/lib/marq."

MARQ_IMAGE_PACKAGES = "marq"

require marq-image.inc
