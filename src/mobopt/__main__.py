from mobopt.cli import run

run()
