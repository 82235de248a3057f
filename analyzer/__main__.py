from analyzer.cli import main

# The guard matters for spawned children (the live checker's): a re-imported main module must not run the CLI.
if __name__ == "__main__":
    main()
