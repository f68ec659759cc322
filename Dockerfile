FROM python:3.11-slim
# libcairo2 for cairosvg (rendering), fonts-dejavu-core for a default font to try.
RUN apt-get update \
 && apt-get install -y --no-install-recommends libcairo2 fonts-dejavu-core \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /srv/deepvecfont
COPY requirements.txt .
RUN pip install --no-cache-dir --extra-index-url https://download.pytorch.org/whl/cpu -r requirements.txt
COPY . .
EXPOSE 7860
# Inside a container the app must listen on all interfaces to be reachable through -p.
CMD ["python", "-m", "app", "--host", "0.0.0.0", "--port", "7860"]
