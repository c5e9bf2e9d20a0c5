#!/usr/bin/env python3
"""Adapts PocketSphinx's US English model to the speakers and microphones of a site.

From recordings of commands as the site's staff say them, through its microphones, this makes an
MLLR transform of the model's means: the file that [speech] adaptation names. PocketSphinx's only
Debian model is US English; speech/README.md has what adaptation does to British voices.

usage: tools/speech/adapt.py LIST.tsv OUT.mllr

LIST.tsv has one recording per line: a WAV file (any rate; relative to the list) and, after a
tab, what was said ("robo clean, clean the oven hall"). Blank lines and lines starting with #
are skipped. Needs sox, sphinxbase-utils, pocketsphinx and sphinxtrain (Debian 12 packages).
Exit status: 0 written, 1 adaptation failed, 2 a mistake in the list (each named LIST:line).
"""

import array
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile

MODEL = os.environ.get("ROBOCLEAN_SPEECH_MODEL", "/usr/share/pocketsphinx/model/en-us/en-us")
DICTIONARY = os.environ.get("ROBOCLEAN_SPEECH_DICT",
                            "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict")
SPHINXTRAIN = "/usr/lib/sphinxtrain"
# One global transform has 3 x 13 x 14 numbers; fewer recordings than this fit the few sentences
# said more than the speakers.
MIN_ALIGNED = 10
# Passes of estimation; the second counts with the first's transform applied.
PASSES = int(os.environ.get("ROBOCLEAN_ADAPT_PASSES", "2"))


class ListError(Exception):
    pass


def words_of(sentence):
    """The words a transcript is said with, as the dictionary spells them."""
    return re.sub(r"[^a-z' ]+", " ", sentence.lower()).split()


def read_dictionary(path):
    words = set()
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.strip():
                words.add(re.sub(r"\(\d+\)$", "", line.split()[0]))
    return words


def read_list(path, dictionary):
    """[(wav path, words, "LIST:line")], or ListError naming every bad line."""
    base = os.path.dirname(os.path.abspath(path))
    recordings, errors = [], []
    with open(path, encoding="utf-8", errors="replace") as f:
        for number, line in enumerate(f, 1):
            line = line.rstrip("\r\n")
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            where = f"{path}:{number}"
            if "\t" not in line:
                errors.append(f"{where}: no tab between the recording and what was said")
                continue
            wav, sentence = line.split("\t", 1)
            wav = os.path.join(base, wav)
            words = words_of(sentence)
            if not os.path.isfile(wav):
                errors.append(f"{where}: {wav}: no such file")
            if not words:
                errors.append(f"{where}: nothing said")
            unknown = [w for w in words if w not in dictionary]
            if unknown:
                errors.append(f"{where}: not in the dictionary: {', '.join(unknown)} "
                              "(say it with words the recogniser knows)")
            recordings.append((wav, words, where))
    if errors:
        raise ListError("\n".join(errors))
    if not recordings:
        raise ListError(f"{path}: no recordings")
    return recordings


def feature_params(model):
    """feat.params as a dict: -lowerf 130 ..."""
    params = {}
    with open(os.path.join(model, "feat.params")) as f:
        for line in f:
            parts = line.split()
            if len(parts) == 2:
                params[parts[0]] = parts[1]
    return params


def sendump_to_mixture_weights(sendump, out):
    """PocketSphinx's 8-bit mixture weights as the float mixture_weights SphinxTrain reads."""
    with open(sendump, "rb") as f:
        data = f.read()
    at = 0

    def u32():
        nonlocal at
        (n,) = struct.unpack_from("<I", data, at)
        at += 4
        return n

    header = {}
    while True:  # strings until one of length 0: a title, then "key value" lines
        n = u32()
        if n == 0:
            break
        parts = data[at:at + n].rstrip(b"\0").decode("ascii", "replace").split()
        at += n
        if len(parts) == 2:
            header[parts[0]] = parts[1]
    if int(header.get("cluster_count", 0)) != 0:
        raise RuntimeError(f"{sendump}: clustered mixture weights are not supported")
    features = int(header.get("feature_count", 1))
    shift = int(header.get("mixw_shift", 10))
    densities, senones = u32(), u32()
    if len(data) - at != features * densities * senones:
        raise RuntimeError(f"{sendump}: {len(data) - at} bytes of weights, "
                           f"expected {features * densities * senones}")
    # Each byte b is a weight of 1.0001 ** -(b << shift), stored feature by density by senone.
    table = [1.0001 ** -(b << shift) for b in range(256)]
    weights = array.array("f", bytes(4 * features * densities * senones))
    for feature in range(features):
        for density in range(densities):
            row = data[at:at + senones]
            at += senones
            for senone, b in enumerate(row):
                weights[(senone * features + feature) * densities + density] = table[b]
    head = b"s3\nversion 1.0\n"
    pad = (len(head) + len(b"endhdr\n")) % 4
    head += b" " * ((4 - pad) % 4) + b"endhdr\n"
    with open(out, "wb") as f:
        f.write(head)
        f.write(struct.pack("=i", 0x11223344))  # byte order mark
        f.write(struct.pack("=IIII", senones, features, densities, len(weights)))
        weights.tofile(f)


def run(command, log):
    with open(log, "ab") as f:
        f.write(("$ " + " ".join(command) + "\n").encode())
        f.flush()
        done = subprocess.run(command, stdout=f, stderr=subprocess.STDOUT)
    if done.returncode != 0:
        raise RuntimeError(f"{os.path.basename(command[0])} failed (exit {done.returncode}); "
                           f"its output is in {log}")


def trainable_model(work, log):
    """The model as SphinxTrain reads it: a text mdef and float mixture weights beside a copy."""
    model = os.path.join(work, "model")
    shutil.copytree(MODEL, model)
    run(["pocketsphinx_mdef_convert", "-text", os.path.join(MODEL, "mdef"),
         os.path.join(model, "mdef.txt")], log)
    sendump_to_mixture_weights(os.path.join(MODEL, "sendump"),
                               os.path.join(model, "mixture_weights"))
    return model


def features(recordings, work, params, log):
    """Each recording as 16 kHz mono PCM, then as the model's cepstra: ids u0000..."""
    raw, mfc = os.path.join(work, "raw"), os.path.join(work, "mfc")
    os.makedirs(raw)
    os.makedirs(mfc)
    ids = []
    for i, (wav, _, where) in enumerate(recordings):
        uid = f"u{i:04d}"
        ids.append(uid)
        try:
            run(["sox", wav, "-D", "-r", "16000", "-b", "16", "-c", "1", "-e", "signed", "-t",
                 "raw", os.path.join(raw, uid + ".raw")], log)
        except RuntimeError as e:
            raise RuntimeError(f"{where}: {wav}: not a recording sox can read ({e})") from None
    control = os.path.join(work, "all.ctl")
    with open(control, "w") as f:
        f.write("\n".join(ids) + "\n")
    fe = ["sphinx_fe", "-c", control, "-di", raw, "-ei", "raw", "-do", mfc, "-eo", "mfc", "-raw",
          "yes", "-input_endian", "little", "-samprate", "16000"]
    for key in ("-lowerf", "-upperf", "-nfilt", "-transform", "-lifter"):
        if key in params:
            fe += [key, params[key]]
    run(fe, log)
    return ids


def align(recordings, ids, work, log):
    """Each recording's transcript as said: where the pauses fell. The decoder, held to the
    sentence by a grammar of it alone, finds them; Baum-Welch otherwise has no path through a
    pause the transcript does not show. Recordings it cannot align are left out."""
    by_sentence = {}
    for uid, (_, words, _) in zip(ids, recordings):
        by_sentence.setdefault(" ".join(words), []).append(uid)
    aligned = {}
    for n, (sentence, uids) in enumerate(by_sentence.items()):
        grammar = os.path.join(work, f"s{n}.gram")
        with open(grammar, "w") as f:
            f.write(f"#JSGF V1.0;\ngrammar s;\npublic <s> = {sentence};\n")
        control, segments = os.path.join(work, f"s{n}.ctl"), os.path.join(work, f"s{n}.seg")
        with open(control, "w") as f:
            f.write("\n".join(uids) + "\n")
        run(["pocketsphinx_batch", "-hmm", MODEL, "-dict", DICTIONARY, "-ctl", control, "-cepdir",
             os.path.join(work, "mfc"), "-cepext", ".mfc", "-jsgf", grammar, "-hypseg", segments,
             "-beam", "1e-100", "-pbeam", "1e-100", "-wbeam", "1e-80", "-bestpath", "no",
             "-logfn", os.path.join(work, f"s{n}.log")], log)
        with open(segments) as f:
            for line in f:
                # uttid S s T t A a L l, then (start frame, acoustic, language, word) per word,
                # then the end frame.
                parts = line.split()
                said = [parts[i + 3] for i in range(9, len(parts) - 1, 4)]
                while said and said[0].startswith(("<", "[")):
                    said.pop(0)
                while said and said[-1].startswith(("<", "[")):
                    said.pop()
                if said and re.sub(r"\(\d+\)", "", " ".join(w for w in said if not
                                                            w.startswith(("<", "[")))) == sentence:
                    aligned[parts[0]] = said
    return aligned


def train_command(model, params, control, transcript, work, accum):
    """Baum-Welch counts of the model over the aligned recordings."""
    bw = [os.path.join(SPHINXTRAIN, "bw"), "-hmmdir", model, "-moddeffn",
          os.path.join(model, "mdef.txt"), "-dictfn", DICTIONARY, "-fdictfn",
          os.path.join(model, "noisedict"), "-ctlfn", control, "-lsnfn", transcript, "-cepdir",
          os.path.join(work, "mfc"), "-cepext", "mfc", "-accumdir", accum, "-timing", "no"]
    if params.get("-model") == "ptm":
        bw += ["-ts2cbfn", ".ptm."]
    for key in ("-feat", "-svspec", "-cmn", "-agc", "-varnorm"):
        if key in params:
            bw += [key, params[key]]
    return bw


def adapt(list_path, out):
    recordings = read_list(list_path, read_dictionary(DICTIONARY))
    work = tempfile.mkdtemp(prefix="roboclean-adapt-")
    log = os.path.join(work, "adapt.log")
    try:
        params = feature_params(MODEL)
        model = trainable_model(work, log)
        ids = features(recordings, work, params, log)
        aligned = align(recordings, ids, work, log)
        if len(aligned) < MIN_ALIGNED:
            raise RuntimeError(f"only {len(aligned)} of {len(ids)} recordings matched their "
                               f"transcript; at least {MIN_ALIGNED} are needed")
        control, transcript = os.path.join(work, "train.ctl"), os.path.join(work, "train.lsn")
        with open(control, "w") as c, open(transcript, "w") as t:
            for uid in ids:
                if uid in aligned:
                    c.write(uid + "\n")
                    t.write(f"<s> {' '.join(aligned[uid])} </s> ({uid})\n")
        transform = os.path.join(work, "mllr")
        for n in range(PASSES):
            # Each pass counts with the transform so far applied, which aligns the speech better;
            # each transform is of the original model.
            accum = os.path.join(work, f"accum{n}")
            os.makedirs(accum)
            bw = train_command(model, params, control, transcript, work, accum)
            if n > 0:
                bw += ["-mllrmat", transform]
            run(bw, log)
            run([os.path.join(SPHINXTRAIN, "mllr_solve"), "-meanfn", os.path.join(model, "means"),
                 "-varfn", os.path.join(model, "variances"), "-outmllrfn", transform,
                 "-accumdir", accum], log)
        shutil.copyfile(transform, out)
        left_out = [wav for uid, (wav, _, _) in zip(ids, recordings) if uid not in aligned]
        print(f"adapt: {out} from {len(aligned)} of {len(ids)} recordings")
        if left_out:
            print(f"adapt: {len(left_out)} did not match their transcript and were left out: "
                  + ", ".join(os.path.basename(w) for w in left_out[:10])
                  + (" ..." if len(left_out) > 10 else ""))
        shutil.rmtree(work)
    except (RuntimeError, OSError) as e:
        print(f"adapt: {e}", file=sys.stderr)
        return 1
    return 0


def main():
    if len(sys.argv) != 3:
        print(__doc__.split("\n\n")[2], file=sys.stderr)
        return 2
    try:
        return adapt(sys.argv[1], sys.argv[2])
    except ListError as e:
        print(e, file=sys.stderr)
        return 2
    except OSError as e:
        print(f"adapt: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
