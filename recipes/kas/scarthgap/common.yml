# meta-marq on scarthgap (docs/install.md, "Yocto layer"): the layers at the
# commits the project checks against, the images' distro settings. Include
# it through a machine file: kas build recipes/kas/scarthgap/qemuarm64.yml
header:
  version: 12

distro: nodistro
target:
  - marq-image-kiosk
  - marq-image-handheld

# The marq git repository; kas passes it through to bitbake:
#   MARQ_GIT_URI="git://git.example.org/marq.git;protocol=https" kas build ...
env:
  MARQ_GIT_URI: ""
  MARQ_GIT_BRANCH: "main"

repos:
  # This repository: meta-marq is its recipes/ folder.
  marq:
    layers:
      recipes:

  bitbake:
    url: https://git.openembedded.org/bitbake
    # branch 2.8
    refspec: 0880963fea4d91a034e4a6e007d23f98658ab986
    layers:
      .: disabled

  openembedded-core:
    url: https://git.openembedded.org/openembedded-core
    # branch scarthgap
    refspec: 543550522f831479f07d332a40ba343c53ae1065
    layers:
      meta:

  meta-openembedded:
    url: https://git.openembedded.org/meta-openembedded
    # branch scarthgap
    refspec: bec755063a8b5da65df626f5749496aadaa4f4bb
    layers:
      meta-oe:
      meta-python:
      meta-multimedia:
      meta-networking:

local_conf_header:
  marq: |
    INIT_MANAGER = "systemd"
    DISTRO_FEATURES:append = " opengl"
