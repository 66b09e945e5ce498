#!/usr/bin/env python3
"""Writes the NMEA logs of the issue-19 demonstration (docs/import.md): a ship at 5 Hz from
12:00:00 UTC on 2026-12-22, accelerating by 0.25 m/s and turning 3 deg per epoch, heading =
course + 5 deg, in two receiver styles, plus a truth CSV. Usage: nmea_demo.py OUTDIR [N]"""
import math, os, sys

def sentence(body):
    x = 0
    for c in body.encode():
        x ^= c
    return "$%s*%02X\n" % (body, x)

def angle(deg, digits, pos, neg):
    a = abs(deg); d = math.floor(a); m = (a - d) * 60.0
    return "%0*d%09.6f,%s" % (digits, d, m, pos if deg >= 0 else neg)

def hhmmss(sod):
    h = int(sod // 3600); m = int((sod - h * 3600) // 60)
    return "%02d%02d%05.2f" % (h, m, sod - h * 3600 - m * 60)

out = sys.argv[1]; n = int(sys.argv[2]) if len(sys.argv) > 2 else 50
os.makedirs(out, exist_ok=True)
lat, lon = 54.1, 10.2
rows = []
for k in range(n):
    sod = 12 * 3600 + 0.2 * k
    sp = 1.5 + 0.25 * k; co = (30.0 + 3.0 * k) % 360; hd = (co + 5.0) % 360; alt = 12.0 + 0.1 * k
    rows.append((sod, lat, lon, alt, sp, co, hd))
    lat += sp * 0.2 * math.cos(math.radians(co)) / 111200.0
    lon += sp * 0.2 * math.sin(math.radians(co)) / (111200.0 * math.cos(math.radians(lat)))
def gga(r): return sentence("GPGGA,%s,%s,%s,1,12,0.8,%.2f,M,40.1,M,," % (hhmmss(r[0]), angle(r[1], 2, 'N', 'S'), angle(r[2], 3, 'E', 'W'), r[3]))
def rmc(r): return sentence("GPRMC,%s,A,%s,%s,%.3f,%.2f,221226,," % (hhmmss(r[0]), angle(r[1], 2, 'N', 'S'), angle(r[2], 3, 'E', 'W'), r[4] * 3600 / 1852, r[5]))
def vtg(r): return sentence("GPVTG,%.2f,T,,M,%.3f,N,%.3f,K" % (r[5], r[4] * 3600 / 1852, r[4] * 3.6))
def hdt(r): return sentence("HEHDT,%.2f,T" % r[6])
open(os.path.join(out, "timed_first.nmea"), "w").write("".join(gga(r) + rmc(r) + vtg(r) + hdt(r) for r in rows))
open(os.path.join(out, "untimed_first.nmea"), "w").write("".join(vtg(r) + hdt(r) + gga(r) + rmc(r) for r in rows))
# Empty headings on every other epoch, and every third epoch without GGA (RMC only).
open(os.path.join(out, "gaps.nmea"), "w").write("".join(
    ("" if k % 3 == 1 else gga(r)) + rmc(r) + vtg(r) + (sentence("HEHDT,,T") if k % 2 else hdt(r)) for k, r in enumerate(rows)))
with open(os.path.join(out, "truth.csv"), "w") as f:
    f.write("k,speed_mps,course_deg,heading_deg,alt_m\n")
    for k, r in enumerate(rows):
        f.write("%d,%.6f,%.6f,%.6f,%.3f\n" % (k, r[4], r[5], r[6], r[3]))
