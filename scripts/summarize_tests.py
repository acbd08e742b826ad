#!/usr/bin/python3
"""Counts test cases in JUnit files (gtest, rostest, lint) and prints 'N passed, M failed'.

A ctest test that failed without leaving a failing case in any JUnit file (a crash, a timeout, a
rostest whose node never reported) still counts as one failure, so a failure can never be hidden. Each failing
case is printed with the first lines of its message, so that a CI log says why, not only what.
"""
import argparse
import os
import re
import sys
import xml.etree.ElementTree as ET

MESSAGE_LINES = 12  # of each failure's message, printed under its name


def cases_in(path):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        return [("%s (unparseable: %s)" % (path, exc), False, str(exc))]
    result = []
    for case in root.iter("testcase"):
        failed = case.find("failure") is not None or case.find("error") is not None
        skipped = case.find("skipped") is not None
        if skipped:
            continue
        message = ""
        for tag in ("failure", "error"):
            element = case.find(tag)
            if element is not None:
                # gtest repeats the message in the text; other writers put it in one of the two
                message += (element.text or "").strip() or (element.get("message") or "")
        result.append(("%s.%s" % (case.get("classname", ""), case.get("name", "")), not failed, message))
    return result


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("dirs", nargs="+")
    parser.add_argument("--ctest-log", action="append", default=[], help="a ctest LastTest.log (once per ctest pass)")
    args = parser.parse_args()

    seen = {}  # (dir, file, case) -> (passed, failure message)
    for top in args.dirs:
        for base, _, files in os.walk(top):
            for name in sorted(files):
                if not name.endswith(".xml"):
                    continue
                # rostest writes a wrapper rostest-*.xml that repeats the cases of the node's own file.
                if name.startswith("rostest-"):
                    continue
                for case, ok, message in cases_in(os.path.join(base, name)):
                    key = (os.path.relpath(base, top), name, case)
                    seen[key] = (ok, message)
    passed = sum(1 for ok, _ in seen.values() if ok)
    failed_cases = [k for k, (ok, _) in seen.items() if not ok]

    ctest_failed = []
    for log in (log for log in args.ctest_log if os.path.exists(log)):
        text = open(log, errors="replace").read()
        for match in re.finditer(r'^\d+/\d+ Test: (\S+)\n.*?^Test (Passed|Failed)', text, re.S | re.M):
            if match.group(2) == "Failed":
                ctest_failed.append(match.group(1))
    extra = max(0, len(ctest_failed) - len(failed_cases))
    for case in failed_cases:
        print("FAILED: %s" % "/".join(case))
        lines = [line for line in seen[case][1].splitlines() if line.strip()]
        for line in lines[:MESSAGE_LINES]:
            print("    " + line[:300])
        if len(lines) > MESSAGE_LINES:
            print("    (%d more lines in %s)" % (len(lines) - MESSAGE_LINES, case[1]))
    for name in ctest_failed:
        print("FAILED (ctest): %s" % name)
    failed = len(failed_cases) + extra
    if passed + failed == 0:
        print("no test ran")
        print("0 passed, 1 failed")
        return 1
    print("%d passed, %d failed" % (passed, failed))
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
