#!/usr/bin/env bash
# The URDFs in models/ are what their generator writes (so the numbers in docs/model.md and in the
# subject files are the ones in the models). Usage: models_test.sh SOURCE_DIR
set -u
cd "$1" || exit 1
fails=0
python3 models/make_human_exo.py | cmp -s - models/human_exo.urdf || { echo "FAIL: models/human_exo.urdf is not what make_human_exo.py writes"; fails=1; }
python3 models/make_human_exo.py --subject models/subject01.json | cmp -s - models/subject01_exo.urdf ||
  { echo "FAIL: models/subject01_exo.urdf is not what make_human_exo.py --subject models/subject01.json writes"; fails=1; }
printf '{"upper_body": {"mass": 40}}' > "${TMPDIR:-/tmp}/hexo_bad_subject.json"
if python3 models/make_human_exo.py --subject "${TMPDIR:-/tmp}/hexo_bad_subject.json" > /dev/null 2> "${TMPDIR:-/tmp}/hexo_bad_subject.err"; then
  echo "FAIL: an incomplete subject file was accepted"; fails=1
elif ! grep -q "segment 'upper_body' needs 'com'" "${TMPDIR:-/tmp}/hexo_bad_subject.err"; then
  echo "FAIL: the message does not name the missing entry: $(cat "${TMPDIR:-/tmp}/hexo_bad_subject.err")"; fails=1
fi
[ "$fails" = 0 ] && echo "ok: models match their generator; a bad subject file is refused"
exit "$fails"
