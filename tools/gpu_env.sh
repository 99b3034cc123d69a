# Sourced by the tools/gpu_*.sh device scripts (wheels of shared/gpu/prepare.sh already in /tmp/site):
# install this checkout there, R = the checkout, then work from /tmp so the checkout is not on sys.path.
export PYTHONPATH=/tmp/site PYTHONUNBUFFERED=1 OPENBLAS_NUM_THREADS=1
python3 -m pip install -q --no-index --no-deps --no-build-isolation --upgrade --target /tmp/site . || exit 1
R=$PWD
cd /tmp
