#!/usr/bin/env bash
# The speech benchmark's corpus: commands of the language (bundled zones) and factory talk,
# synthesized with espeak-ng in several voices and speeds as 16 kHz 16-bit mono PCM, each also
# mixed with factory noise (sox) at 10 dB SNR. Writes DIR/manifest.tsv:
#   file <TAB> kind (command|other) <TAB> noisy (0|1) <TAB> the sentence said <TAB> voice/speed
# Usage: tools/speech/make_corpus.sh DIR     (then: build/bench/speech_bench DIR/manifest.tsv)
# sox -R: fixed seeds for the noise and the dither, so the corpus is the same bytes every run.
set -euo pipefail
out=${1:?usage: make_corpus.sh DIR}
mkdir -p "$out/clean" "$out/noisy"
commands=(
  "clean next to the coffee roaster urgently" "clean the oven hall" "clean zone three"
  "clean line two" "clean the oven hall and the packing aisle" "robot two clean line two"
  "clean by the sieve" "hoover the mixer bay" "clean the flour silo right away"
  "clean the west wall within twenty minutes" "clean the packing aisle by three pm"
  "don't clean next to the coffee roaster" "cancel the packing task" "where is robot one"
  "what is robot two doing" "how much battery does robot three have" "what is left to clean"
  "are there any allergen alerts" "team status" "pause robot two" "resume robot two"
  "send robot one home" "stop cleaning" "send everyone home" "clean zone five"
  "clean the roaster floor priority two" "clean by the flour silo and the sieve corner"
  "robot three clean the oven hall" "cancel the oven hall" "yes" "no"
  "clean the loading door urgently" "clean under the roaster" "robot one go home"
)
talk=(
  "the oven hall is warm today" "did you see the delivery at the loading door"
  "we need more flour in the silo" "the coffee roaster is making a strange noise"
  "line two is running behind schedule" "can you pass me the clipboard"
  "lunch break starts in ten minutes" "the packing aisle is busy this morning"
  "I will check the mixer after the meeting" "robots are cleaning the floor again"
  "the sieve corner needs a new filter" "shift change is at two"
  "please sign the hygiene sheet" "has anyone seen the forklift keys"
  "the west wall door is stuck" "turn the radio down please"
  "the supervisor wants a report by noon" "we are out of gloves"
  "the allergen audit is next week" "stop by my office later"
  "clean the oven hall" "where is the coffee"
)
voices=(en-us en-gb en-gb-x-rp en-gb-scotland en+f3 en-us+m3)
speeds=(150 175 200)
# Factory noise: a machine hum with harmonics over brown noise, with a little clatter.
noise="$out/factory-noise.wav"
sox -R -n -r 16000 -b 16 -c 1 "$noise" synth 30 brownnoise synth 30 sine 100 \
  synth 30 sine 200 vol 0.5 2>/dev/null ||
  sox -R -n -r 16000 -b 16 -c 1 "$noise" synth 30 brownnoise
: >"$out/manifest.tsv"
n=0
say() {  # kind text voice speed
  local kind=$1 text=$2 voice=$3 speed=$4 name wav said
  name=$(printf "%04d" "$n")
  n=$((n + 1))
  said=$text
  [[ $kind == command ]] && said="robo clean, $text"
  wav="$out/clean/$name.wav"
  espeak-ng -v "$voice" -s "$speed" -w "$out/tmp.wav" "$said"
  # 0.3 s of silence either side, as a microphone hears it.
  sox -R "$out/tmp.wav" -r 16000 -b 16 -c 1 -e signed "$wav" pad 0.3 0.3
  sox -R "$wav" -t raw "$out/clean/$name.raw"
  printf '%s\t%s\t0\t%s\t%s/%s\n' "clean/$name.raw" "$kind" "$said" "$voice" "$speed" \
    >>"$out/manifest.tsv"
  # 10 dB SNR: noise RMS = speech RMS / 10^(10/20).
  local s_rms n_rms dur gain
  s_rms=$(sox "$wav" -n stat 2>&1 | awk '/RMS +amplitude/ {print $3}')
  dur=$(soxi -D "$wav")
  n_rms=$(sox "$noise" -n trim 0 "$dur" stat 2>&1 | awk '/RMS +amplitude/ {print $3}')
  gain=$(awk -v s="$s_rms" -v n="$n_rms" 'BEGIN {printf "%.6f", s / (n * 3.16228)}')
  sox -R -m "$wav" -v "$gain" "$noise" -t raw -r 16000 -b 16 -c 1 -e signed \
    "$out/noisy/$name.raw" trim 0 "$dur"
  printf '%s\t%s\t1\t%s\t%s/%s\n' "noisy/$name.raw" "$kind" "$said" "$voice" "$speed" \
    >>"$out/manifest.tsv"
  rm -f "$wav"
}
i=0
for text in "${commands[@]}"; do
  for k in 0 1 2 3 4 5; do  # six renditions each: voice and speed vary
    v=${voices[$(((i + k) % ${#voices[@]}))]}
    s=${speeds[$(((i + 2 * k) % ${#speeds[@]}))]}
    say command "$text" "$v" "$s"
  done
  i=$((i + 1))
done
for text in "${talk[@]}"; do
  for k in 0 1 2 3 4; do
    v=${voices[$(((i + k) % ${#voices[@]}))]}
    s=${speeds[$(((i + k) % ${#speeds[@]}))]}
    say other "$text" "$v" "$s"
  done
  i=$((i + 1))
done
rm -f "$out/tmp.wav"
echo "$n utterances ($((n * 2)) files with the noisy copies) in $out/manifest.tsv"
