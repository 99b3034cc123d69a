cd "$(dirname "$0")/.."
# run with the venv active (python with warp-lang on PATH)
export OPENBLAS_NUM_THREADS=1 PYTHONPATH=$PWD
for re in 4.0 2.1; do
  for A in 0.02 0.03 0.05 0.1 0.2; do
    python -m warp_mps.pressure_noise still-water --set particle_shifting=$A --set radius_laplacian=$re --name "A=$A re=$re" 2>&1 | grep -v -e CUDA -e "^variant"
  done
  for A in 0.02 0.05; do
    python -m warp_mps.pressure_noise still-water --set particle_shifting=$A --set radius_laplacian=$re --set higher_order_laplacian=true --name "HL A=$A re=$re" 2>&1 | grep -v -e CUDA -e "^variant"
  done
done
