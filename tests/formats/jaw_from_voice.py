#!/usr/bin/env python3
"""keyrig jaw against recordings whose sound and silences are known: synthetic bursts (a voiced
harmonic tone, onsets and lengths random) and espeak-ng words joined by measured silences.
The jaw, read back with `keyrig sample`, must open (above half its range) within 60 ms of every
onset, be closed (below a fifth) over every silence of 300 ms or more from 200 ms after it
began, and the show must stay within 12 keys per second of the recording (15 per second of its
sound alone: a few keys per syllable, not one per sample).
    jaw_from_voice.py KEYRIG WORKDIR"""
import json, math, os, random, shutil, struct, subprocess, sys, wave

keyrig, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
RATE = 22050


def write_wav(path, samples):
    with wave.open(path, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(RATE)
        w.writeframes(b"".join(struct.pack("<h", max(-32767, min(32767, int(s * 32767)))) for s in samples))


def read_wav(path):
    with wave.open(path, "rb") as w:
        assert w.getsampwidth() == 2 and w.getnchannels() == 1, path
        data = w.readframes(w.getnframes())
        return w.getframerate(), [v / 32768 for v in struct.unpack("<%dh" % (len(data) // 2), data)]


def check(name, samples, sounds, quiet=None):
    """sounds: [(onset_s, end_s)] of the recording's sounds; quiet: [(start_s, end_s)] of its
    silences (default: between the sounds)."""
    audio = os.path.join(work, name + ".wav")
    show = os.path.join(work, name + ".json")
    write_wav(audio, samples)
    made = subprocess.run([keyrig, "jaw", audio, "-o", show], capture_output=True, text=True)
    assert made.returncode == 0, made.stderr
    keys = json.load(open(show))["channels"][0]["keys"]
    length = len(samples) / RATE
    out = subprocess.run([keyrig, "sample", show, "--from", "0", "--to", "%.3f" % length, "--step", "0.005"],
                         capture_output=True, text=True, check=True).stdout.splitlines()[1:]
    jaw = [(float(t), float(v)) for t, v in (line.split(",") for line in out)]
    failures = []
    worst_open = 0.0
    for start, end in sounds:
        opened = [t for t, v in jaw if start <= t <= start + 0.060 and v > 0.5]
        late = (min(t for t, v in jaw if t >= start and v > 0.5) - start) if any(
            t >= start and v > 0.5 for t, v in jaw) else float("inf")
        worst_open = max(worst_open, late)
        if not opened:
            failures.append("sound at %.3f s: the jaw is above half only %.0f ms later" % (start, late * 1000))
    silences = quiet if quiet is not None else [(a[1], b[0]) for a, b in zip(sounds, sounds[1:])] + [(sounds[-1][1], length)]
    checked = 0
    worst_closed = 0.0
    for start, end in silences:
        if end - start < 0.300:
            continue
        checked += 1
        during = [v for t, v in jaw if start + 0.200 <= t <= end - 0.005]
        worst_closed = max([worst_closed] + during)
        if max(during) >= 0.2:
            failures.append("silence %.3f–%.3f s: the jaw reaches %.2f" % (start, end, max(during)))
    voiced = sum(e - s for s, e in sounds)
    per_second = len(keys) / length
    print("jaw %s: %d sounds, %d silences of 300 ms or more; opened within %.0f ms at worst, closed below %.2f; "
          "%d keys, %.1f per second of the recording (%.1f per second of its sound)" %
          (name, len(sounds), checked, worst_open * 1000, worst_closed, len(keys), per_second, len(keys) / voiced))
    if per_second > 12:
        failures.append("%.1f keys per second of the recording (at most 12)" % per_second)
    if len(keys) / voiced > 15:
        failures.append("%.1f keys per second of sound (at most 15: a few per syllable)" % (len(keys) / voiced))
    for f in failures:
        print("FAIL %s: %s" % (name, f))
    return not failures


def voice_band_amplitude(window):
    n = len(window)
    total = 0.0
    for k in range(max(1, round(300 * n / RATE)), round(3000 * n / RATE) + 1):
        re = sum(v * math.cos(2 * math.pi * k * i / n) for i, v in enumerate(window))
        im = sum(v * math.sin(2 * math.pi * k * i / n) for i, v in enumerate(window))
        total += re * re + im * im
    return math.sqrt(total)


def voice_onset(w):
    n = RATE // 100
    amplitudes = [voice_band_amplitude(w[i:i + n]) for i in range(0, len(w) - n, n)]
    loudest = max(amplitudes)
    return next(i for i, a in enumerate(amplitudes) if a >= 0.25 * loudest) * n


def silence(seconds):
    return [0.0] * int(seconds * RATE)


# 1. Bursts: a voiced tone (150 Hz with harmonics to 3 kHz, as a vowel), random loudness.
rng = random.Random(7)
samples, sounds, t = silence(0.4), [], 0.4
for i in range(12):
    length = rng.uniform(0.12, 0.5)
    level = rng.uniform(0.25, 0.8)
    f0 = rng.uniform(110, 220)
    n = int(length * RATE)
    for k in range(n):
        x = sum(math.sin(2 * math.pi * f0 * h * k / RATE) / h for h in range(1, int(3000 / f0)))
        ramp = min(1.0, k / (0.005 * RATE), (n - k) / (0.005 * RATE))  # 5 ms edges, no click
        samples.append(0.35 * level * x * ramp)
    sounds.append((t, t + length))
    t += length
    gap = rng.uniform(0.3, 0.8)
    samples += silence(gap)
    t += gap
ok = check("bursts", samples, sounds)

# 2. Speech: espeak-ng words, each trimmed to its sound, joined by known silences.
espeak = shutil.which("espeak-ng")
if espeak is None:
    print("FAIL speech: espeak-ng is not installed (scripts/setup installs it)")
    ok = False
else:
    samples, sounds, quiet, t = silence(0.5), [], [], 0.5
    for word in ["hello", "my", "name", "is", "keyrig", "welcome", "to", "the", "haunted", "mansion"]:
        path = os.path.join(work, "word.wav")
        subprocess.run([espeak, "-w", path, word], check=True)
        rate, w = read_wav(path)
        assert rate == RATE, rate
        peak = max(abs(v) for v in w)
        audible = [i for i, v in enumerate(w) if abs(v) > 0.02 * peak]
        w = w[audible[0]:audible[-1] + 1]  # the word, from its first audible sample to its last
        # A word's onset: the first 10 ms whose voice-band amplitude (300–3000 Hz, by a DFT of
        # the window) reaches a quarter of the word's loudest window's: the syllable the jaw
        # opens for, not the hiss of a plosive (mostly above 3 kHz) or a murmured /m/ before it.
        onset = voice_onset(w)
        samples += w
        sounds.append((t + onset / RATE, t + len(w) / RATE))
        t += len(w) / RATE
        gap = rng.uniform(0.35, 0.7)
        samples += silence(gap)
        quiet.append((t, t + gap))  # nothing audible at all
        t += gap
    ok = check("speech", samples, sounds, quiet) and ok
sys.exit(0 if ok else 1)
