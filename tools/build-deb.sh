#!/bin/sh
# Builds the Debian package (cpack -G DEB) in build-deb/ with prefix /usr (-O2: GCC 12 at -O3
# reports a false -Wrestrict in agents/), then checks that it
# holds the binaries, the unit, the sysusers/tmpfiles files, the config and the factory map.
set -eu
cd "$(dirname "$0")/.."
DIR="${1:-build-deb}"
cmake -S . -B "$DIR" -G Ninja -DCMAKE_INSTALL_PREFIX=/usr -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS_RELEASE="-O2 -DNDEBUG" \
  -DROBOCLEAN_BUILD_TESTS=OFF -DROBOCLEAN_BUILD_BENCH=OFF >/dev/null
cmake --build "$DIR" -j "${JOBS:-2}"
DIR="$(cd "$DIR" && pwd)"
(cd "$DIR" && cpack -G DEB >/dev/null)
DEB="$(ls "$DIR"/roboclean_*.deb | head -1)"
CONTENTS="$(dpkg-deb -c "$DEB")"
missing=0
for f in ./usr/bin/roboclean ./usr/sbin/robocleand ./lib/systemd/system/robocleand.service \
  ./usr/lib/sysusers.d/roboclean.conf ./usr/lib/tmpfiles.d/roboclean.conf \
  ./etc/roboclean/roboclean.toml ./usr/share/roboclean/factory.map \
  ./usr/share/roboclean/factory.zones.toml ./usr/share/roboclean/nir/allergen-model.json ./usr/share/roboclean/www/index.html \
  ./usr/share/doc/roboclean/examples/roboclean.neato.toml; do
  if ! echo "$CONTENTS" | grep -q " $f\$"; then
    echo "build-deb: $f is missing from $DEB" >&2
    missing=1
  fi
done
dpkg-deb -I "$DEB" | grep -E "^ (Package|Version|Depends|Installed-Size):"
rm -rf "$DIR/control" && dpkg-deb -e "$DEB" "$DIR/control" && grep -q "systemd-sysusers" "$DIR/control/postinst" &&
  grep -qx "/etc/roboclean/roboclean.toml" "$DIR/control/conffiles"
# The packaged config must validate against the packaged map and zones.
rm -rf "$DIR/root" && dpkg-deb -x "$DEB" "$DIR/root"
sed "s|/usr/share/roboclean|$DIR/root/usr/share/roboclean|g" "$DIR/root/etc/roboclean/roboclean.toml" \
  >"$DIR/check.toml"
STATE_DIRECTORY=/tmp "$DIR/root/usr/sbin/robocleand" --config "$DIR/check.toml" --check-config
[ "$missing" -eq 0 ] && echo "build-deb: $DEB ok"
