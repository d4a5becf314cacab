# meta-marq on wrynose (docs/install.md, "Yocto layer"): the layers at the
# commits the project checks against, the images' distro settings. Include
# it through a machine file: kas build recipes/kas/wrynose/qemuarm64.yml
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
    # branch 2.18
    refspec: fae9db3168dbff1b8c76fe9c6726a9687ff97514
    layers:
      .: disabled

  openembedded-core:
    url: https://git.openembedded.org/openembedded-core
    # branch wrynose
    refspec: ef022bf82d79015802309d14c28b13373ebe53f5
    layers:
      meta:

  meta-openembedded:
    url: https://git.openembedded.org/meta-openembedded
    # branch wrynose
    refspec: 6bf0d8ad57b33950bab4c7f6c037e1ccb6f6e2eb
    layers:
      meta-oe:
      meta-python:
      meta-multimedia:
      meta-networking:

local_conf_header:
  marq: |
    INIT_MANAGER = "systemd"
    DISTRO_FEATURES:append = " opengl"
