#!/bin/sh
# The compiler launcher of cotrans' builds (CMakeLists.txt): ccache with its base directory at
# this source tree, so that every tree of every clone (build/release, the sanitizer and fuzz
# trees, the trees the tests configure, a clone for CI in another place) compiles with paths
# relative to its source and reuses the objects another clone compiled. The working directory is
# not hashed (it differs between clones; the debug information of a cached object names the tree
# that compiled it first).
here=$(cd "$(dirname "$0")/.." && pwd)
CCACHE_BASEDIR="$here" CCACHE_NOHASHDIR=1 exec ccache "$@"
