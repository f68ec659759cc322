"""python -m app [--host 127.0.0.1] [--port 7860] [--checkpoint PATH] [--share]"""
import argparse
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m app")
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--port", type=int, default=7860)
    p.add_argument("--checkpoint", default=os.path.join(ROOT, "assets", "deepvecfont.pt"))
    p.add_argument("--share", action="store_true", help="ask Gradio for a public share link")
    a = p.parse_args(argv)
    import gradio as gr

    with gr.Blocks(title="DeepVecFont studio") as demo:
        gr.Markdown("# DeepVecFont studio")
        if not os.path.exists(a.checkpoint):
            gr.Markdown(f"The model is not there yet: no checkpoint at `{a.checkpoint}`. "
                        "Train one with `python -m model.train` (see the README).")
    demo.launch(server_name=a.host, server_port=a.port, share=a.share)


if __name__ == "__main__":
    main()
