"""Prints something that is not a plan and exits 0."""

print("Segmentation fault? no: just some text\nwith (unbalanced parentheses\n42")
