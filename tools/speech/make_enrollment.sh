#!/usr/bin/env bash
# A synthetic enrollment set for tools/speech/adapt.py: what a site would record of its staff
# saying commands at its microphones, here espeak-ng's six voices of the benchmark corpus at two
# other speeds. No sentence of it is in the corpus (tools/speech/make_corpus.sh), so the
# benchmark measures adaptation to the speakers, not to the sentences. Writes DIR/list.tsv.
# Usage: tools/speech/make_enrollment.sh DIR   (then: tools/speech/adapt.py DIR/list.tsv OUT)
set -euo pipefail
out=${1:?usage: make_enrollment.sh DIR}
mkdir -p "$out/wav"
sentences=(
  "robo clean, clean the mixer bay" "robo clean, clean the roaster floor"
  "robo clean, clean the west wall urgently" "robo clean, clean line two and the oven hall"
  "robo clean, clean the sieve corner by four pm" "robo clean, clean zone seven within ten minutes"
  "robo clean, clean the packing aisle priority one" "robo clean, robot one clean the flour silo"
  "robo clean, robot two pause" "robo clean, resume robot one" "robo clean, stop robot three"
  "robo clean, send robot three home" "robo clean, where is robot two"
  "robo clean, what is robot one doing" "robo clean, how much battery does robot one have"
  "robo clean, cancel the flour silo" "robo clean, cancel task ten"
  "robo clean, don't clean the mixer bay" "robo clean, any allergen alerts"
  "robo clean, what is the team doing" "robo clean, pause everyone" "robo clean, never mind"
  "robo clean, clean near the loading door right away" "robo clean, sweep the oven hall"
  "robo clean, vacuum the packing aisle" "robo clean, clean zone two and zone four"
  "robo clean, robot three go home" "robo clean, clean by the coffee roaster"
  "robo clean, clean under the sieve" "robo clean, clean the loading door within half an hour"
  "the night shift starts at ten" "the mixer needs a new belt"
)
voices=(${ENROLL_VOICES:-en-us en-gb en-gb-x-rp en-gb-scotland en+f3 en-us+m3})
speeds=(160 190)
: >"$out/list.tsv"
n=0
for voice in "${voices[@]}"; do
  for speed in "${speeds[@]}"; do
    for said in "${sentences[@]}"; do
      name=$(printf "%04d" "$n")
      n=$((n + 1))
      espeak-ng -v "$voice" -s "$speed" -w "$out/tmp.wav" "$said"
      # 16 kHz, 0.3 s of quiet either side, as a microphone hears it; no dither.
      sox "$out/tmp.wav" -D -r 16000 -b 16 -c 1 -e signed "$out/wav/$name.wav" pad 0.3 0.3
      printf 'wav/%s.wav\t%s\n' "$name" "$said" >>"$out/list.tsv"
    done
  done
done
rm -f "$out/tmp.wav"
echo "$n recordings in $out/list.tsv"
