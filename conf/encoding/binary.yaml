# Binary: ceil(log2(N_d + 1)) bits per flight, indices above N_d penalised; conflicts reduced to
# quadratic with product (ancilla) qubits and AND-gate penalties, counted as ancilla_qubits.
# See atmexp/qubo/encodings/binary.py.
defaults:
  - /schema.encoding.binary
name: binary
