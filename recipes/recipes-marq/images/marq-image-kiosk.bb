SUMMARY = "marq kiosk: a fixed AR display with its camera and exhibit switches"
DESCRIPTION = "marqd on the KMS display with the exhibit controller \
(marq-exhibitd) for the exhibit's GPIO switches; read-only root, data \
partition at /var/lib/marq."

MARQ_IMAGE_PACKAGES = "marq marq-exhibitd"

require marq-image.inc
