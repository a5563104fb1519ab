#!/usr/bin/env python3
"""The issue-10 targets, per segment, for every flight of scripts/flights.toml.

Usage (from the repository root, after `cargo build --release -p bridge`):
    python3 scripts/targets_table.py [--bridge PATH] [--out DIR] [--reuse] [--set train|heldout]
                                     [--roma-from DIR]

For each flight it runs `bridge fly SCRIPT --cueing all --out DIR/NAME` (or, with
--reuse, reads a report.json already there) and prints one markdown table per set:
per segment (the whole flight when the script numbers none) the perceived score
(report.json `perceived.score`, lower is better) of roma / clwf / still / mpc /
mpc-oracle, ROMA's, the still seat's and the oracle's perception false cues (% of ticks, any
channel) beside the still seat's, and which targets of docs/design.md §5.4 are met:

    S  ROMA <= still seat           C  ROMA <= 0.7 x CLWF (segments with onset content)
    M  ROMA <= 1.25 x causal MPC    F  ROMA false cues <= 1 % of ticks

A target is marked `y` (met), `n` (missed) or `-` (impossible on this seat: even
the oracle MPC misses it there; for F, both the oracle and the still seat
miss it; for M, not applicable). It only reads what the
bridge writes.

--roma-from DIR takes the `roma` seat from DIR/NAME/report.json (a `bridge fly
--cueing roma` run) and every other seat from --out: a change to ROMA alone
(which moves neither CLWF, the still seat nor the MPCs) is then scored without
flying the MPCs again.
"""
import argparse
import json
import os
import subprocess
import sys
import tomllib

SEATS = ('roma', 'clwf', 'still', 'mpc', 'mpc-oracle')


def seat(seg, name):
    return next((s for s in seg['seats'] if s.get('seat') == name), None)


def score(seg, name):
    s = seat(seg, name)
    return s['perceived']['score'] if s and 'perceived' in s else float('nan')


def false_pct(seg, name):
    s = seat(seg, name)
    return 100.0 * s['perceived']['false_cues']['any_fraction'] if s and 'perceived' in s else float('nan')


def mark(ok, possible=True):
    return 'y' if ok else ('n' if possible else '-')


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--bridge', default=os.path.join('target', 'release', 'bridge'))
    ap.add_argument('--out', default=os.path.join('out', 'targets'))
    ap.add_argument('--reuse', action='store_true', help='read existing reports, fly nothing')
    ap.add_argument('--set', choices=('train', 'heldout'))
    ap.add_argument('--roma-from', help='take the roma seat from DIR/NAME/report.json')
    a = ap.parse_args()
    flights = tomllib.load(open(os.path.join('scripts', 'flights.toml'), 'rb'))['flight']
    totals = {}
    for fset in ('train', 'heldout'):
        if a.set and a.set != fset:
            continue
        print(f'\n### {fset}\n')
        print('| flight | segment | roma | clwf | still | mpc | oracle | false % roma / still / oracle | S C M F |')
        print('|---|---|---|---|---|---|---|---|---|')
        t = totals.setdefault(fset, dict(n=0, S=0, Sp=0, C=0, Cn=0, Cp=0, M=0, F=0, Fp=0))
        for f in (f for f in flights if f['set'] == fset):
            name = f['script'].replace('jsbsim:scripts/', 'jsbsim_').replace('scripts/', '').removesuffix('.xml')
            out = os.path.join(a.out, name)
            if not a.reuse:
                p = subprocess.run([a.bridge, 'fly', f['script'], '--cueing', 'all', '--quiet', '--out', out],
                                   capture_output=True, text=True)
                if p.returncode:
                    print(f'| {name} | exit {p.returncode}: {p.stderr.strip()[-160:]} |')
                    continue
            rep = json.load(open(os.path.join(out, 'report.json')))
            segs = rep['segments'] or [rep['whole_flight']]
            if a.roma_from:
                new = json.load(open(os.path.join(a.roma_from, name, 'report.json')))
                for seg, nseg in zip(segs, new['segments'] or [new['whole_flight']]):
                    assert seg['name'] == nseg['name'], (name, seg['name'], nseg['name'])
                    seg['seats'] = [x for x in seg['seats'] if x.get('seat') != 'roma'] + [seat(nseg, 'roma')]
            for seg in segs:
                sc = {n: score(seg, n) for n in SEATS}
                fr, fs, fo = (false_pct(seg, n) for n in ('roma', 'still', 'mpc-oracle'))
                onset = any(seg['onset_content'].values())
                s_ok = sc['roma'] <= sc['still']
                s_pos = sc['mpc-oracle'] <= sc['still']
                c_ok = sc['roma'] <= 0.7 * sc['clwf']
                c_pos = sc['mpc-oracle'] <= 0.7 * sc['clwf']
                m_ok = sc['roma'] <= 1.25 * sc['mpc']
                f_ok = fr <= 1.0
                f_pos = min(fo, fs) <= 1.0
                t['n'] += 1
                t['S'] += s_ok
                t['Sp'] += s_pos
                t['M'] += m_ok
                t['F'] += f_ok
                t['Fp'] += f_pos
                if onset:
                    t['Cn'] += 1
                    t['C'] += c_ok
                    t['Cp'] += c_pos
                marks = ' '.join([mark(s_ok, s_pos), mark(c_ok, c_pos) if onset else '·', mark(m_ok),
                                  mark(f_ok, f_pos)])
                print(f"| {name} | {seg['name']} | " + ' | '.join(f'{sc[n]:.2f}' for n in SEATS)
                      + f' | {fr:.1f} / {fs:.1f} / {fo:.1f} | {marks} |')
    print()
    for fset, t in totals.items():
        print(f"{fset}: {t['n']} segments; ROMA <= still {t['S']} (oracle {t['Sp']}); "
              f"<= 0.7 CLWF {t['C']} of {t['Cn']} with onset content (oracle {t['Cp']}); "
              f"<= 1.25 MPC {t['M']}; false cues <= 1 % {t['F']} (oracle or still {t['Fp']})")


if __name__ == '__main__':
    sys.exit(main())
