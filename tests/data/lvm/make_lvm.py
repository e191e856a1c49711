"""Writes the small LVM test files in this folder (Python 3 standard library only).

Every value is an analytic function of the sample index, printed the way LabVIEW prints it
(6 decimals, or 7 significant digits in exponent form), so the tests in tests/lvm.rs recompute
the expected numbers themselves. Run from this folder: `python3 make_lvm.py`.
"""
import math

EOL = "\r\n"  # LabVIEW writes CR-LF


def f6(x, comma=False):
    s = "%.6f" % x
    return s.replace(".", ",") if comma else s


def force(i, fs):
    return 10.0 * math.sin(0.3 * i)


def acc(i, fs):
    return 0.5 * math.cos(0.45 * i) + 0.01 * (i % 7)


def file_header(sep="Tab", dec=".", multi="No", xcols="One", tab="\t"):
    lines = [
        "LabVIEW Measurement" + tab,
        "Writer_Version" + tab + "2",
        "Reader_Version" + tab + "2",
        "Separator" + tab + sep,
    ]
    if dec is not None:
        lines.append("Decimal_Separator" + tab + dec)
    lines += [
        "Multi_Headings" + tab + multi,
        "X_Columns" + tab + xcols,
        "Time_Pref" + tab + "Relative",
        "Operator" + tab + "h16",
        "Date" + tab + "2026/12/18",
        "Time" + tab + "05:30:00.0",
        "***End_of_Header***" + tab,
        tab,
    ]
    return lines


def segment_header(n_rows, units, delta_x, x0="0.0000000000000000E+0", multi_x=False, tab="\t"):
    # With X_Columns Multi a value sits in its channel's column, after an empty X column cell.
    def row(tag, vals):
        if multi_x:
            return tag + "".join(tab + v + tab for v in vals)
        return tag + "".join(tab + v for v in vals) + tab
    n = len(units)
    return [
        "Channels" + tab + str(n) + tab * (2 * n if multi_x else n),
        row("Samples", [str(n_rows)] * n),
        row("Date", ["2026/12/18"] * n),
        row("Time", ["05:30:00.0"] * n),
        row("Y_Unit_Label", units),
        row("X_Dimension", ["Time"] * n),
        row("X0", [x0] * n),
        row("Delta_X", [delta_x] * n),
        "***End_of_Header***" + tab * (2 * n + 1 if multi_x else n + 1),
    ]


def write(name, lines):
    with open(name, "w", newline="") as f:
        f.write(EOL.join(lines) + EOL)


# 1. LVM 2.0, tab, decimal point, one X column, 51200 S/s (Delta_X exact in exponent form).
fs = 51200.0
rows = 64
lines = file_header() + segment_header(rows, ["Newtons", "g"], "1.953125E-5")
lines.append("X_Value\tForce\tAcceleration\tComment")
for i in range(rows):
    lines.append("\t".join([f6(i / fs), f6(force(i, fs)), f6(acc(i, fs))]))
write("one_x_column.lvm", lines)

# 2. Decimal comma, no X values (empty first cells), 25600 S/s.
fs = 25600.0
rows = 40
lines = file_header(dec=",", xcols="No") + segment_header(rows, ["Volts", "m/s^2"], "3,906250E-5")
lines.append("X_Value\tExcitation (Trigger)\tResponse (Trigger)\tComment")
for i in range(rows):
    lines.append("\t" + f6(force(i, fs), True) + "\t" + f6(acc(i, fs), True))
write("decimal_comma_no_x.lvm", lines)

# 3. One X column before each channel (X_Columns Multi), 4000 S/s (Delta_X 0.000250).
fs = 4000.0
rows = 30
lines = file_header(multi="Yes", xcols="Multi") + segment_header(rows, ["g", "g", "g"], "0.000250", multi_x=True)
lines.append("X_Value\tax\tX_Value\tay\tX_Value\taz\tComment")
for i in range(rows):
    t = f6(i / fs)
    lines.append("\t".join([t, f6(acc(i, fs)), t, f6(-acc(i, fs)), t, f6(2 * acc(i, fs))]))
write("multi_x_columns.lvm", lines)

# 4. NI's 51200/31 S/s: Delta_X prints as 0.000605 and the stamps step 0.000605/0.000606.
fs = 51200.0 / 31.0
rows = 4096
lines = file_header() + segment_header(rows, ["g"], "0.000605")
lines.append("X_Value\tacc\tComment")
for i in range(rows):
    lines.append(f6(i / fs) + "\t" + f6(acc(i, fs)))
write("rate_51200_over_31.lvm", lines)

# 5. Two segments of the same channels, each with its header; the second starts where the
#    first ends (X0), comma separator, no Decimal_Separator tag (LVM 1.0).
fs = 1000.0
rows = 20
lines = file_header(sep="Comma", dec=None, multi="Yes", tab=",")
for seg in range(2):
    x0 = "%.16E" % (seg * rows / fs)
    lines += segment_header(rows, ["N", "g"], "0.001000", x0=x0, tab=",")
    lines.append("X_Value,force,acc,Comment")
    for j in range(rows):
        i = seg * rows + j
        lines.append(",".join([f6(i / fs), f6(force(i, fs)), f6(acc(i, fs))]))
    lines.append("")
write("two_segments_comma.lvm", lines)

# 6. An unused channel (LabVIEW keeps it as an empty column), a comment column with text, a
#    channel whose heading carries its unit, Latin-1 degree sign, LF line ends.
fs = 10.0
rows = 12
lines = file_header() + segment_header(rows, ["MPa", "\xb0C", "ml"], "0.100000")
lines.append("X_Value\tPressure ABS. (MPa)\tTemperature (\xb0C)\tUntitled\tComment")
for i in range(rows):
    lines.append("\t".join([f6(i / fs), f6(1.5 + 0.01 * i), f6(20.0 + 0.1 * i), "", "OK" if i % 3 else "LOST COMMUNICATION"]))
with open("empty_channel_latin1.lvm", "w", newline="", encoding="latin-1") as f:
    f.write("\n".join(lines) + "\n")
