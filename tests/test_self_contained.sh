#!/usr/bin/env bash
# The clone is self-contained: no tracked text file refers to a path outside
# the repository.
#
#   usage: test_self_contained.sh SOURCE_ROOT
#
# The tracked files are those `git ls-files` lists; without git or a .git
# directory the test fails (it cannot know what to check, and must not pass
# unchecked). Binary files are skipped. A line fails when it holds
#   1. a reference to the project's material kept beside the clone: the
#      shared folder one level up, its method, interface and style pages or
#      its data folder, or the interface contract by name (the repository
#      documents these in docs/METHOD.md and docs/FORMATS.md);
#   2. a path under a user's or a machine's own root (the work, home and root
#      folders, macOS Users), or a home-relative path (a tilde and a slash);
#   3. any other absolute path, unless its first component is a system
#      directory a script may use on any machine at run time (usr, bin, sbin,
#      lib, lib32, lib64, etc, dev, proc, sys, tmp, var, opt, run) or one of the
#      placeholders the tests and docs use for paths that exist nowhere (abs,
#      nonexistent). An absolute path is a slash at the start of a word (line
#      start, blank, quote, backquote, bracket, '=', ':' or ',') followed by a
#      name and a slash; a URL's "//" is not one. .gitignore files are
#      skipped by this rule: their leading-slash patterns are relative to the
#      repository;
#   4. a relative path that climbs out: more "../" in a row than the file
#      lies folders below the root.
# Each hit is printed as FILE:LINE: rule: text. The patterns below are built
# from pieces so that this file does not match itself.
set -u

fail() {
    echo "test_self_contained: $*" >&2
    exit 1
}

root=${1:-}
[ -n "$root" ] || fail "usage: test_self_contained.sh SOURCE_ROOT"
[ -d "$root" ] || fail "$root: not a directory"
command -v git >/dev/null 2>&1 ||
    fail "git is not installed: cannot list the tracked files, so nothing was checked"
git -C "$root" rev-parse --git-dir >/dev/null 2>&1 ||
    fail "$root: not a git checkout (no .git): cannot list the tracked files, so nothing was checked"
cd "$root" || fail "$root: cannot enter"
top=$(git rev-parse --show-toplevel) || fail "$root: git rev-parse failed"
cd "$top" || fail "$top: cannot enter"

files=()
while IFS= read -r -d '' f; do
    [ -f "$f" ] && [ ! -L "$f" ] && files+=("$f")
done < <(git ls-files -z) || true
[ "${#files[@]}" -gt 0 ] || fail "git ls-files lists no files in $top"

# pieces
up='\.\.'
sh='shared'
contract='CLI_''CONTRACT'
w='(^|[[:space:]"'"'"'`([<=:,])' # what may stand before a path's leading slash
machine='(work|home|root|Users)'
allowed=' usr bin sbin lib lib32 lib64 etc dev proc sys tmp var opt run abs nonexistent '

hits=$(mktemp) || fail "mktemp failed"
trap 'rm -f "$hits"' EXIT

grep_rule() { # RULE REGEX: every matching line
    local rule=$1 re=$2
    grep -InHE -- "$re" "${files[@]}" 2>/dev/null | awk -v r="$rule" '{
        i = index($0, ":"); j = index(substr($0, i + 1), ":")
        print substr($0, 1, i + j - 1) ": " r ": " substr($0, i + j + 1) }' >>"$hits"
}

grep_rule "the shared folder beside the clone" "${up}/${sh}([/[:space:]\"'\`)]|$)"
grep_rule "the project's material outside the repository" "${sh}/((METHOD|${contract}|STYLE)\.md|data/)"
grep_rule "the interface contract outside the repository (see docs/FORMATS.md)" "${contract}"
grep_rule "a user's or a machine's own folder" "${w}/${machine}(/|[[:space:]\"'\`)]|$)"
grep_rule "a home-relative path" "${w}~/"

# rules 3 and 4: one grep over every file, then the rare hits get their text
nogit=()
for f in "${files[@]}"; do
    case "$f" in .gitignore | */.gitignore) ;; *) nogit+=("$f") ;; esac
done
{
    grep -InoHE -- "${w}/[A-Za-z0-9][A-Za-z0-9_.+-]*/" "${nogit[@]}" 2>/dev/null |
        awk -v allowed="$allowed" '{
            n = split($0, a, ":"); f = a[1]; ln = a[2]
            m = substr($0, length(f) + length(ln) + 3)
            sub(/^[^\/]*\//, "", m); sub(/\/$/, "", m)
            if (index(allowed, " " m " ") == 0)
                print f "\t" ln "\tan absolute path outside the system folders (/" m "/)" }'
    grep -InoHE -- "(${up}/)+" "${files[@]}" 2>/dev/null |
        awk '{
            n = split($0, a, ":"); f = a[1]; ln = a[2]
            ups = length(substr($0, length(f) + length(ln) + 3)) / 3
            depth = gsub(/\//, "/", f)
            if (ups > depth)
                print f "\t" ln "\ta relative path that climbs out of the repository (" ups " levels up from depth " depth ")" }'
} | while IFS=$'\t' read -r f line rule; do
    echo "$f:$line: $rule: $(sed -n "${line}p" "$f")" >>"$hits"
done

if [ -s "$hits" ]; then
    sort -t: -k1,1 -k2,2n -k3 "$hits" | uniq
    n=$(cut -d: -f1,2 "$hits" | sort -u | wc -l)
    echo "test_self_contained: $n line(s) refer to paths outside the repository" >&2
    exit 1
fi
echo "test_self_contained: ${#files[@]} tracked files, no reference outside the repository"
