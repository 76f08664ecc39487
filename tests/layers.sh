#!/usr/bin/env bash
# Layers point down only (DESIGN.md): an #include "dir/..." from a file of a layer may name
# only that layer or one below it, and only components/, bench/ and the test tools may
# include Fast DDS. Chromium's checkdeps in a few lines. Usage: layers.sh [SOURCE_DIR]
#
#   apps -> components -> supervisor -> core -> learning, plant
set -uo pipefail
root="${1:-$(cd "$(dirname "$0")/.." && pwd)}"
cd "$root" || exit 2
declare -A allowed=(
  [plant]="plant"
  [learning]="learning"
  [core]="core learning plant"
  [supervisor]="supervisor core learning plant"
  [components]="components supervisor core learning plant"
  [apps]="apps components supervisor core learning plant"
  [bench]="bench components supervisor core learning plant"
)
# Third-party headers a layer must not see (the pure layers: no DDS, no YAML, no JSON, no log).
declare -A forbidden=(
  [plant]="fastdds fastrtps yaml-cpp nlohmann spdlog"
  [learning]="fastdds fastrtps yaml-cpp nlohmann spdlog"
  [core]="fastdds fastrtps"
  [supervisor]="fastdds fastrtps"
)
bad=0
for layer in "${!allowed[@]}"; do
  [ -d "$layer" ] || continue
  while IFS= read -r hit; do
    file="${hit%%:*}" rest="${hit#*:}" line="${rest%%:*}" text="${rest#*:}"
    inc="$(sed -nE 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*["<]([^">]+)[">].*/\1/p' <<<"$text")"
    [ -n "$inc" ] || continue
    top="${inc%%/*}"
    if [[ "$text" =~ \" ]] && [ "$top" != "$inc" ] && [ -d "$top" ]; then
      case " ${allowed[$layer]} " in
        *" $top "*) ;;
        *) echo "$file:$line: $layer/ may not include $inc ($top/ is not below $layer/)"; bad=1 ;;
      esac
    fi
    for f in ${forbidden[$layer]:-}; do
      if [ "$top" = "$f" ] || [[ "$inc" == "$f"* ]]; then
        echo "$file:$line: $layer/ may not include $inc (third-party: $f)"; bad=1
      fi
    done
  done < <(grep -rnE '^[[:space:]]*#[[:space:]]*include' "$layer" --include='*.hpp' --include='*.cpp' --include='*.h' --include='*.cc')
done
# The generated DDS types (iterum.h, iterumPubSubTypes.h) are components'/bench's/tests' only.
while IFS= read -r hit; do
  echo "$hit: the generated DDS types belong to components/"; bad=1
done < <(grep -rnE '#[[:space:]]*include[[:space:]]*"iterum(PubSubTypes)?\.h"' plant learning core supervisor apps 2>/dev/null)
if [ "$bad" -eq 0 ]; then echo "layers: every include points down"; fi
exit "$bad"
